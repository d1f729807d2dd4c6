"""The command line: the demo runs end to end and writes a picture."""

from __future__ import annotations

import numpy as np

from seqspa.cli import main


def test_kinematics_prints_fk_and_ik_and_writes_a_picture(tmp_path, capsys):
    out = tmp_path / "kinematics.png"
    assert main(["kinematics", "--test", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "FK(home)" in printed
    assert "IK: 8 solutions" in printed
    import matplotlib.image

    image = matplotlib.image.imread(out)
    assert image.shape[0] >= 300 and image.shape[1] >= 400
    assert np.std(image[..., :3]) > 0.05  # not a blank picture


def test_urdf_command_prints_an_existing_file(capsys):
    assert main(["urdf"]) == 0
    path = capsys.readouterr().out.strip()
    assert path.endswith(".urdf")
    with open(path) as handle:
        assert "gripper_mount_joint" in handle.read()
