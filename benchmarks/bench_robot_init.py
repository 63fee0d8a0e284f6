"""Robots of one's own: ``robot init`` on URDFs with meshes, and an uploaded robot to its first plan.

    python -m benchmarks.bench_robot_init [--repeat N] [--urdf PATH ...]

Times ``infer_robot`` + writing and loading the robot.toml (what ``gait-designer robot init`` does,
in-process) on the test variants and on any URDF given (e.g. a 40-joint humanoid with meshes from the
PyPI package example-robot-data, when it is installed); and the upload path of the designer — unpack a
zipped robot folder, infer, load, plan ``sway`` at its defaults — as one tab would.  Aims: robot init
≤ 2 s on a 40-joint URDF with meshes; an upload ≤ 3 s to its first plan.
"""
from __future__ import annotations

import argparse
import io
import tempfile
import zipfile
from pathlib import Path

from benchmarks.harness import median_time, print_table

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = ROOT / "tests" / "data" / "variants"
INIT_AIM_S = 2.0
UPLOAD_AIM_S = 3.0


def _example_robot_data() -> list[Path]:
    from gait_designer.testing.public_robots import PUBLIC_BIPEDS, example_robot_data

    share = example_robot_data()
    names = ("talos_data/robots/talos_full_v2.urdf", *PUBLIC_BIPEDS.values())
    return [share / n for n in names if (share / n).is_file()]


def _init_once(urdf: Path) -> int:
    """One cold ``robot init``: the mesh and model caches are emptied first."""
    from gait_designer.robots import geometry, load_robot, model
    from gait_designer.robots.robot_init import infer_robot
    from gait_designer.robots.robot_toml import robot_toml_text

    geometry._visuals_cached.cache_clear()
    model._load_cached.cache_clear()
    inferred = infer_robot(urdf)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "robot.toml").write_text(robot_toml_text(inferred, urdf=str(urdf)))
        return load_robot(tmp).dof


def _zip(folder: Path) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for f in folder.rglob("*"):
            if f.is_file():
                z.write(f, f.relative_to(folder).as_posix())
    return buf.getvalue()


def _upload_once(content: bytes) -> None:
    from gait_designer.app.robot_upload import unpack_robot
    from gait_designer.planners import plan

    with tempfile.TemporaryDirectory() as tmp:
        up = unpack_robot("bot.zip", content, Path(tmp))
        plan(up.robot, "sway")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--urdf", type=Path, action="append", default=[])
    args = ap.parse_args(argv)
    urdfs = [VARIANTS / "arms_head" / "robot.urdf", VARIANTS / "package_meshes" / "robot.urdf",
             *_example_robot_data(), *args.urdf]
    rows = []
    for urdf in urdfs:
        dof = _init_once(urdf)
        med, p95 = median_time(lambda u=urdf: _init_once(u), repeat=args.repeat, warmup=0)
        name = urdf.parent.name if urdf.stem == "robot" else urdf.stem
        rows.append((name, dof, 1000 * med, 1000 * p95, f"{INIT_AIM_S / med:.1f}x"))
    print_table("robot init (infer, write, load)", ("URDF", "joints", "median ms", "p95 ms", "aim/median"), rows)
    content = _zip(VARIANTS / "package_meshes")
    med, p95 = median_time(lambda: _upload_once(content), repeat=args.repeat, warmup=1)
    print_table("upload to first plan (unzip, infer, load, plan sway)", ("robot", "median ms", "p95 ms", "aim/median"),
                [("package_meshes (mk3 legs)", 1000 * med, 1000 * p95, f"{UPLOAD_AIM_S / med:.1f}x")])


if __name__ == "__main__":
    main()
