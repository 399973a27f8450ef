"""Exports: .LS (byte-identical to the reference example), CSV and ROS JSON round trips."""
from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.export import read_csv, read_ls, to_csv, to_ls, to_ros_json
from armplan.robot.dynamics import rnea_fanuc
from armplan.trajectory.quintic import quintic_trajectory

REF_LS = Path("/work/shared/reference/example-fanuc-program.LS")
P18 = np.deg2rad([[32.71, 18.70, -45.98, 0, -44.02, -32.71], [25.56, 25.22, -36.52, 0, -53.48, -25.56],
                  [22.87, 23.40, -31.67, 0, -58.33, -22.87], [5.59, 25.86, -20.73, 0, -69.27, -5.59],
                  [4.13, 26.68, -19.24, 0, -70.76, -4.13], [1.96, 27.37, -20.01, 0, -69.99, -1.96],
                  [-12.97, 32.68, -19.61, 0, -70.39, 12.97], [-21.07, 50.49, -29.24, 0, -60.76, 21.07]])


def _result(with_tau=True):
    tr = quintic_trajectory(P18)
    s = tr.sample_uniform(0.01)
    d = {"t": s.t.tolist(), "q": s.q.tolist(), "qd": s.qd.tolist(), "qdd": s.qdd.tolist()}
    if with_tau:
        import sys
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "trajectory"))
        from _refchain import get_chain
        d["tau"] = rnea_fanuc(get_chain(), s.q, s.qd, s.qdd, payload=165.0).tolist()
    return {"joint_path": P18.tolist(), "trajectory": d}, tr


def test_ls_matches_reference_example():
    if not REF_LS.exists():
        pytest.skip("reference example not available")
    text = to_ls({"joint_path": P18.tolist()}, "PATHP18", comment="paper P1-P8",
                 timestamp=datetime(2026, 1, 1, 12, 0, 0))
    assert text == REF_LS.read_text()
    np.testing.assert_allclose(read_ls(REF_LS.read_text()), P18, atol=np.radians(5e-4))


def test_ls_round_trip_and_speeds():
    res, tr = _result()
    text = to_ls(res, "armplan1", timestamp=datetime(2026, 1, 1))
    assert text.startswith("/PROG  ARMPLAN1\n") and text.endswith("/END\n")
    np.testing.assert_allclose(read_ls(text), P18, atol=np.radians(5e-4))
    mn = [ln for ln in text.splitlines() if ":J P[" in ln]
    assert len(mn) == 8 and "FINE" in mn[0] and "FINE" in mn[-1]
    assert all("CNT100" in ln for ln in mn[1:-1])
    pct = [int(ln.split("] ")[1].split("%")[0]) for ln in mn]
    assert pct[0] == 50 and all(1 <= p <= 100 for p in pct)
    from armplan.trajectory.limits import VEL_MAX
    overall = np.abs(np.asarray(res["trajectory"]["qd"])).max(axis=0) / VEL_MAX
    assert max(pct[1:]) == int(np.ceil(100 * overall.max()))   # the fastest move sets the top %
    # knots given explicitly give (within the sampling step) the percentages of the nearest-sample search
    res["trajectory"]["knots"] = tr.knots.tolist()
    mn2 = [ln for ln in to_ls(res, timestamp=datetime(2026, 1, 1)).splitlines() if ":J P[" in ln]
    pct2 = [int(ln.split("] ")[1].split("%")[0]) for ln in mn2]
    assert np.abs(np.subtract(pct, pct2)).max() <= 1
    assert "LINE_COUNT\t= 10;" in text


def test_ls_errors():
    with pytest.raises(InputError, match="name"):
        to_ls({"joint_path": P18.tolist()}, "1ABC")
    with pytest.raises(InputError, match="at most 8"):
        to_ls({"joint_path": P18.tolist()}, "ABCDEFGHIJ")
    bad = P18.copy()
    bad[3, 4] = np.radians(130)
    with pytest.raises(InputError, match=r"result.joint_path\[3\]\[4\]: J5 = 130.000 deg is outside"):
        to_ls({"joint_path": bad.tolist()})
    with pytest.raises(InputError, match="result.joint_path: missing"):
        to_ls({})
    with pytest.raises(InputError, match="ls: no /POS"):
        read_ls("/PROG X\n/END\n")


def test_csv_round_trip():
    res, _ = _result()
    text = to_csv(res)
    head = text.splitlines()[0].split(",")
    assert head[:2] == ["t_s", "q1_rad"] and "qd6_rad_s" in head and "qdd1_rad_s2" in head
    assert head[-1] == "tau6_Nm" and len(head) == 25
    back = read_csv(text)
    for k in ("t", "q", "qd", "qdd", "tau"):
        np.testing.assert_allclose(back[k], np.asarray(res["trajectory"][k]), rtol=1e-9, atol=1e-9)


def test_ros_json_urdf_convention():
    res, _ = _result()
    msg = to_ros_json(res)
    json.dumps(msg)  # JSON-serialisable
    assert msg["joint_names"] == ["J1", "J2", "J3", "J4", "J5", "J6"]
    tr = res["trajectory"]
    q, qd, tau = (np.asarray(tr[k]) for k in ("q", "qd", "tau"))
    pts = msg["points"]
    assert len(pts) == len(tr["t"])
    pos = np.array([p["positions"] for p in pts])
    np.testing.assert_allclose(pos[:, 2], q[:, 1] + q[:, 2])
    np.testing.assert_allclose(pos[:, [0, 1, 3, 4, 5]], q[:, [0, 1, 3, 4, 5]])
    vel = np.array([p["velocities"] for p in pts])
    np.testing.assert_allclose(vel[:, 2], qd[:, 1] + qd[:, 2])
    eff = np.array([p["effort"] for p in pts])
    # power is convention independent: tau_u . qd_u = tau_f . qd_f
    np.testing.assert_allclose((eff * vel).sum(1), (tau * qd).sum(1), rtol=1e-9, atol=1e-6)
    k = 37
    tfs = pts[k]["time_from_start"]
    assert tfs["sec"] + tfs["nanosec"] * 1e-9 == pytest.approx(tr["t"][k], abs=1e-9)
    assert 0 <= tfs["nanosec"] < 1_000_000_000


def test_trajectory_shape_errors():
    res, _ = _result(with_tau=False)
    res["trajectory"]["qd"] = res["trajectory"]["qd"][:-1]
    with pytest.raises(InputError, match=r"result.trajectory.qd: must have shape"):
        to_csv(res)
    with pytest.raises(InputError, match="result.trajectory: missing"):
        to_ros_json({"joint_path": P18.tolist()})


def test_export_file(tmp_path):
    from armplan.errors import UnknownNameError
    from armplan.export import export_file
    res, _ = _result()
    for fmt, fname in (("ls", "p.ls"), ("csv", "p.csv"), ("ros-json", "p.json")):
        out = export_file(res, fmt, tmp_path / fname, name="PLAN1")
        assert out.stat().st_size > 100
    assert "/PROG  PLAN1" in (tmp_path / "p.ls").read_text()
    assert json.loads((tmp_path / "p.json").read_text())["joint_names"][0] == "J1"
    with pytest.raises(UnknownNameError, match="unknown export format 'xls'"):
        export_file(res, "xls", tmp_path / "x")
