"""Test-side Chain built from the reference json (used until/unless armplan.robot provides one)."""
from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

REF = Path("/work/shared/reference/fanuc-r2000ic-165f.json")


def reference_chain() -> SimpleNamespace:
    """Chain with the contract's fields, from the reference json (URDF convention)."""
    d = json.loads(REF.read_text())
    rows = d["kinematics"]["urdf_chain"]
    origins = np.zeros((6, 4, 4))
    axes = np.zeros((6, 3))
    for i in range(6):
        origins[i] = np.eye(4)
        origins[i, :3, 3] = rows[i]["origin_xyz"]
        axes[i] = rows[i]["axis"]
    flange = np.eye(4)
    flange[:3, 3] = rows[6]["origin_xyz"]
    links = d["inertials"]["links"][1:]
    masses = np.array([lk["mass_kg"] for lk in links], float)
    coms = np.array([lk["com_m"] for lk in links], float)
    inertias = np.zeros((6, 3, 3))
    for i, lk in enumerate(links):
        t = lk["inertia_kgm2"]
        inertias[i] = [[t["ixx"], t["ixy"], t["ixz"]],
                       [t["ixy"], t["iyy"], t["iyz"]],
                       [t["ixz"], t["iyz"], t["izz"]]]
    return SimpleNamespace(origins=origins, axes=axes, masses=masses, coms=coms,
                           inertias=inertias, flange=flange, base=np.eye(4),
                           gravity=np.array([0.0, 0.0, -9.81]))


def get_model():
    """The robot package's default model, or None when it is not available."""
    try:
        from armplan.robot.model import load_robot
        return load_robot()
    except Exception:
        return None


def get_chain():
    """The robot package's chain when it exists, else the reference-json chain."""
    m = get_model()
    return m.chain if m is not None else reference_chain()
