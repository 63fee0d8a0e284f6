"""Public robot descriptions that a package registry ships: the PyPI package ``example-robot-data``.

It installs its URDFs and meshes as data under ``<site-packages>/cmeel.prefix/share/example-robot-data``
(no importable module), so they are found by path.  Used by ``tests/test_public_robots.py`` and
``benchmarks/bench_robot_init.py``.
"""
from __future__ import annotations

import sysconfig
from pathlib import Path

#: name → URDF path inside the package's ``robots`` folder: full-size humanoids in their makers' conventions
PUBLIC_BIPEDS: dict[str, str] = {
    "talos": "talos_data/robots/talos_reduced.urdf",        # PAL Robotics TALOS, 1.75 m, 90 kg, arms and grippers
    "romeo": "romeo_description/urdf/romeo_small.urdf",     # Aldebaran Romeo, 1.4 m, mesh feet
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",      # Unitree G1, contact spheres under the feet
    "icub": "icub_description/robots/icub_reduced.urdf",    # IIT iCub: root link facing backwards, Y_UP meshes
}


def example_robot_data() -> Path:
    """The ``robots`` folder of example-robot-data (it may not exist when the package is not installed)."""
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"


def public_biped(name: str) -> Path:
    """The URDF of a :data:`PUBLIC_BIPEDS` robot; :class:`FileNotFoundError` saying what to install."""
    path = example_robot_data() / PUBLIC_BIPEDS[name]
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: install the test extra (pip install -e '.[test]'), which "
                                "brings the PyPI package example-robot-data")
    return path
