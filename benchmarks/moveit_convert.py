"""Time of reading + converting one MoveIt scene and request into an armplan-world/2 world, and loading it.

Reads the MotionBenchMaker Panda problems straight from the shared tarball (members read into memory
first, so file-system time is not counted; YAML parsing is). The robot model is loaded once (cached
per URDF); its first load is reported separately.

    python benchmarks/moveit_convert.py [--scenes 70] [--repeats 3]
"""
from __future__ import annotations

import argparse
import statistics
import tarfile
import time
from pathlib import Path

from armplan.convert.moveit import convert, robot_model
from armplan.world import world_from_dict

MBM = Path("/work/shared/benchmarks/mbm-panda")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--mbm", default=str(MBM))
    ap.add_argument("--scenes", type=int, default=70, help="scenes, spread over the 7 scenarios")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    mbm = Path(a.mbm)
    urdf, srdf = mbm / "panda_spherized.urdf", mbm / "panda.srdf"
    with tarfile.open(mbm / "problems.tar.bz2") as t:
        names = sorted(m.name for m in t.getmembers() if m.name.endswith(".yaml") and "/scene" in m.name)
        step = max(1, len(names) // a.scenes)
        pairs = [(t.extractfile(n).read().decode(), t.extractfile(n.replace("/scene", "/request")).read().decode())
                 for n in names[::step][:a.scenes]]
    t0 = time.perf_counter()
    robot_model(urdf, srdf, "panda_arm")
    first = time.perf_counter() - t0
    conv, load, cpu = [], [], []
    for _ in range(a.repeats):
        for scene, request in pairs:
            c0 = time.process_time()
            t0 = time.perf_counter()
            d = convert(scene, request, urdf, srdf)
            t1 = time.perf_counter()
            world_from_dict(d)
            t2 = time.perf_counter()
            cpu.append(time.process_time() - c0)
            conv.append(t1 - t0)
            load.append(t2 - t0)
    ms = lambda v: f"median {1e3 * statistics.median(v):.2f} ms, p95 {1e3 * sorted(v)[int(0.95 * len(v))]:.2f} ms"
    print(f"robot model first load: {1e3 * first:.0f} ms (once per URDF)")
    print(f"YAML read + convert, {len(conv)} conversions of {len(pairs)} scenes: {ms(conv)}")
    print(f"YAML read + convert + world load (schema + values): {ms(load)}")
    print(f"  the same in CPU time of this process (what the load of other processes does not inflate): {ms(cpu)}")


if __name__ == "__main__":
    main()
