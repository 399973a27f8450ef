"""python-fcl reference objects for the collision tests (units: metres), shared by the tests that check armplan's
capsule distances against fcl."""
from __future__ import annotations

import numpy as np


def fcl_capsule(fcl, a: np.ndarray, b: np.ndarray, r: float):
    """An fcl capsule of radius ``r`` whose axis runs from ``a`` to ``b`` (fcl's capsules lie along their local z)."""
    axis = b - a
    ln = float(np.linalg.norm(axis))
    z = axis / ln if ln > 1e-9 else np.array([0, 0, 1.0])
    x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
    x /= np.linalg.norm(x)
    return fcl.CollisionObject(fcl.Capsule(r, max(ln, 1e-9)), fcl.Transform(np.stack([x, np.cross(z, x), z], 1),
                                                                            0.5 * (a + b)))


def fcl_obstacles(fcl, o) -> list:
    """fcl objects for every sphere, box, oriented box, cylinder and capsule of an ``Obstacles``."""
    objs = [fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(c)) for c, r in zip(o.sphere_centers, o.sphere_radii)]
    objs += [fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(c)) for c, h in zip(o.box_centers, o.box_half)]
    objs += [fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(r, c))
             for c, r, h in zip(o.obox_centers, o.obox_rot, o.obox_half)]
    objs += [fcl.CollisionObject(fcl.Cylinder(rc, 2 * hh), fcl.Transform(r, c))
             for c, r, rc, hh in zip(o.cyl_centers, o.cyl_rot, o.cyl_radius, o.cyl_half)]
    objs += [fcl_capsule(fcl, a, b, rc) for a, b, rc in zip(o.cap_p0, o.cap_p1, o.cap_radius)]
    return objs
