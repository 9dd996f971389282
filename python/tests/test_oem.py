"""massx.truth(..., oem=, oem_version=) writes the CLI's OEM files (issue 25, item 9).

Environment as for test_massx.py: MASSX_CLI, MASSX_ROOT, PYTHONPATH.
"""

import os
import subprocess

import pytest

import massx

MASSX = os.environ["MASSX_CLI"]
ROOT = os.environ["MASSX_ROOT"]
ISS = os.path.join(ROOT, "configs", "paper-2.1-iss.json")


def test_oem_version_1_is_the_clis_files(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    py, cli = tmp_path / "py.oem", tmp_path / "cli.oem"
    massx.truth(massx.Scenario.load(ISS), plan="drift-stop", revs=2, oem=str(py), oem_version="1.0")
    subprocess.run([MASSX, "truth", ISS, "--plan", "drift-stop", "--revs", "2", "--oem", str(cli),
                    "--oem-version", "1.0"], check=True, capture_output=True)
    for body in ("thrower", "catcher", "payload"):
        a = (tmp_path / f"py-{body}.oem").read_text()
        assert a == (tmp_path / f"cli-{body}.oem").read_text()
        assert a.startswith("CCSDS_OEM_VERS = 1.0\nCREATION_DATE = 2023-11-14T22:13:20.000000\n")
    assert not py.exists()


def test_oem_version_is_checked(tmp_path):
    with pytest.raises(massx.InputError, match="--oem-version"):
        massx.truth(massx.Scenario.load(ISS), plan="drift-stop", oem=str(tmp_path / "x.oem"), oem_version="3.0")
