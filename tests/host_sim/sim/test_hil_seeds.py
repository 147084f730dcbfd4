"""tools/avr/hil_seeds.py: the ratio table of AVR / native runs over seeds (from summaries), and
one native run through the options it passes to build/host/hil."""
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tools" / "avr"))
import hil_seeds  # noqa: E402


def summary(mcp, y, samples=100, est=0.1, start=1.5):
    return {"rmse_samples": samples, "run_start_s": start,
            "rmse_deg": {"mcp": mcp, "pip": 0.3, "dip": 0.4}, "rmse_tip_mm": {"x": 0.3, "y": y},
            "estimate_rmse_deg": {"mcp": est, "pip": est, "dip": est}}


def test_ratios_per_seed_and_pooled_over_the_samples():
    native = [summary(0.2, 0.3, samples=100), summary(0.4, 0.3, samples=300)]
    avr = [summary(0.22, 0.36, samples=100), summary(0.4, 0.27, samples=300)]
    shifted = [[summary(0.18, 0.33), summary(0.21, 0.27)], []]
    rows = hil_seeds.table([1, 2], native, avr, shifted)
    assert [r["seed"] for r in rows] == [1, 2, "pooled", "pooled, every native run"]
    assert rows[0]["MCP deg"]["ratio"] == pytest.approx(1.1)
    assert rows[0]["tip y mm"]["ratio"] == pytest.approx(1.2)
    assert rows[0]["MCP deg"]["native_shifted_ratio"] == pytest.approx([0.9, 1.05])
    assert "native_shifted_ratio" not in rows[1]["MCP deg"]
    # pooled: the RMSE of all samples, each seed's mean square weighted by its samples
    assert rows[2]["MCP deg"]["native"] == pytest.approx(math.sqrt((100 * 0.04 + 300 * 0.16) / 400))
    assert rows[2]["MCP deg"]["avr"] == pytest.approx(math.sqrt((100 * 0.0484 + 300 * 0.16) / 400))
    assert rows[2]["estimate MCP deg"]["ratio"] == pytest.approx(1.0)
    # and against every native run, the shifted ones included
    assert rows[3]["seed"] == "pooled, every native run"
    assert rows[3]["MCP deg"]["native"] == pytest.approx(
        math.sqrt((100 * 0.04 + 300 * 0.16 + 100 * 0.18 ** 2 + 100 * 0.21 ** 2) / 600))


def test_without_shifted_runs_there_is_one_pooled_row():
    rows = hil_seeds.table([1], [summary(0.2, 0.3)], [summary(0.2, 0.3)], [[]])
    assert [r["seed"] for r in rows] == [1, "pooled"]


def test_a_run_without_a_figure_has_no_ratio(capsys):
    bad = summary(0.2, 0.3)
    bad["rmse_tip_mm"]["y"] = None  # never in RUN on the trajectory
    rows = hil_seeds.table([1], [summary(0.2, 0.3)], [bad], [[]])
    assert rows[0]["tip y mm"]["ratio"] is None and rows[1]["tip y mm"]["avr"] is None
    hil_seeds.print_table(rows)
    out = capsys.readouterr().out
    assert "| 1 |" in out and "| pooled |" in out


def test_the_table_marks_what_is_outside_ten_percent_and_unaligned_starts(capsys):
    rows = hil_seeds.table([1], [summary(0.2, 0.3)], [summary(0.21, 0.36, start=1.51)], [[]])
    hil_seeds.print_table(rows)
    out = capsys.readouterr().out
    assert "1.20 *" in out and "1.05 (" in out and "1.05 *" not in out
    assert "different ticks" in out


def test_a_native_run_takes_the_options_the_tool_gives(tmp_path):
    hil = ROOT / "build" / "host" / "hil"
    if not hil.exists():
        pytest.skip("build/host/hil not built")
    s = hil_seeds.run_hil(tmp_path / "n", 1, (1.3, 1.5), ["--accel-cal", "off", "--duration", "1"], False,
                          ROOT / "build")
    assert s["run_start_s"] == pytest.approx(1.5) and s["final_state"] == "RUN"


def test_bad_options_are_refused():
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "avr" / "hil_seeds.py"), "--shifts", "-1"],
                          capture_output=True, text=True)
    assert done.returncode != 0 and "--shifts must be >= 0" in done.stderr
