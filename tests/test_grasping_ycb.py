"""The optional YCB downloader: URLs and the archive parser, on local files (no network)."""

from __future__ import annotations

import io
import tarfile

import numpy as np
import pytest

from seqspa.generated_objects import generate_object
from seqspa.grasping.ycb import extract_mesh, ycb_url
from seqspa.objects import load_mesh, write_object


def _archive(path, members: dict[str, bytes]) -> None:
    with tarfile.open(path, "w:gz") as tar:
        for name, data in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))


def test_urls_name_the_google_16k_archives():
    assert ycb_url("mustard_bottle").endswith("/google/006_mustard_bottle_google_16k.tgz")
    assert ycb_url("021_bleach_cleanser").endswith("/google/021_bleach_cleanser_google_16k.tgz")


def test_the_parser_extracts_the_mesh_of_a_ycb_style_archive(tmp_path):
    obj = generate_object("tomato_soup_can")
    obj_text = write_object(obj, tmp_path / "src")["obj"].read_bytes()
    archive = tmp_path / "005_tomato_soup_can_google_16k.tgz"
    _archive(
        archive,
        {
            "005_tomato_soup_can/google_16k/textured.obj": obj_text,
            "005_tomato_soup_can/google_16k/texture_map.png": b"\x89PNG",
            "../../escape.obj": b"v 0 0 0\n",  # never written: only known member names are read
        },
    )
    path = extract_mesh(archive, "tomato_soup_can", tmp_path / "ycb")
    assert path == tmp_path / "ycb" / "tomato_soup_can" / "tomato_soup_can.obj"
    assert not (tmp_path / "escape.obj").exists()
    loaded = load_mesh(path)
    np.testing.assert_allclose(loaded.extents, obj.extents, atol=1e-6)
    assert loaded.mass_kg == pytest.approx(0.349)


def test_bad_archives_are_clear_errors(tmp_path):
    empty = tmp_path / "empty.tgz"
    _archive(empty, {"004_sugar_box/google_16k/readme.txt": b"hi"})
    with pytest.raises(ValueError, match="no mesh found"):
        extract_mesh(empty, "sugar_box", tmp_path)
    junk = tmp_path / "junk.tgz"
    junk.write_bytes(b"not a tar file")
    with pytest.raises(ValueError, match="not a readable tar"):
        extract_mesh(junk, "sugar_box", tmp_path)
