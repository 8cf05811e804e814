"""Each batch script in scripts/ runs in its short mode and writes its report."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = sorted((Path(__file__).resolve().parents[1] / "scripts").glob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_script_short_mode(script, campaign_dir):
    out = campaign_dir("out")  # the session's nominal design in its cache: not designed again
    proc = subprocess.run([sys.executable, str(script), "--short", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (out / "report.md").exists()
    assert "failed" not in proc.stdout
    assert "NRMSE" in proc.stdout or "theta_deg" in proc.stdout or "phi_deg" in proc.stdout


def test_there_are_scripts_for_each_kind_of_manoeuvre():
    assert {p.stem for p in SCRIPTS} >= {"doublets", "climb_descent", "turns"}
