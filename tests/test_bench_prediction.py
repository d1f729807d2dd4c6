"""The prediction benchmark runs end to end and writes the documented, finite fields."""

from __future__ import annotations

import json
import math

from seqspa.bench import prediction as bench

REQUIRED = (
    "bezier_update_ms_median",
    "bezier_update_ms_p90",
    "kalman_update_ms_median",
    "kalman_update_ms_p90",
    "bezier_err_1p5s_linear_m",
    "kalman_err_1p5s_linear_m",
    "bezier_err_1p5s_varying_m",
    "kalman_err_1p5s_varying_m",
    "multi_model_err_1p5s_wander_m",
    "default_update_ms_median",
    "worst_error_ratio_to_best",
)


def test_benchmark_writes_finite_fields(tmp_path, capsys):
    out = tmp_path / "pred.json"
    assert bench.main(["--json", str(out), "--trials", "1", "--seed", "3"]) == 0
    result = json.loads(out.read_text())
    for key in REQUIRED:
        assert math.isfinite(result[key]), key
    for family in bench.FAMILIES:
        for tag in ("0p5s", "1p5s"):
            for name in bench.PREDICTORS:
                for suffix in ("m", "p90_m"):
                    value = result[f"{name}_err_{tag}_{family}_{suffix}"]
                    assert math.isfinite(value) and value >= 0.0
            assert math.isfinite(result[f"ratio_bezier_kalman_err_{tag}_{family}"])
            assert result[f"ratio_default_best_err_{tag}_{family}"] <= result["worst_error_ratio_to_best"]
    assert result["bezier_status_counts"].get("updated", 0) == result["bezier_updates"] > 0
    table = capsys.readouterr().out
    assert "bezier" in table and "update time" in table and "ratio" in table
    assert "multi_model" in table and "best-of-three" in table
    assert result["default_predictor"] == bench.DEFAULT_PREDICTOR == "multi_model"
    assert result["default_update_ms_median"] == result["multi_model_update_ms_median"]
    assert "wander" in bench.FAMILIES


def test_benchmark_is_deterministic_in_its_errors():
    a = bench.run(trials=1, seed=5)
    b = bench.run(trials=1, seed=5)
    assert a["bezier_err_1p5s_varying_m"] == b["bezier_err_1p5s_varying_m"]
    assert a["kalman_err_0p5s_circular_m"] == b["kalman_err_0p5s_circular_m"]
