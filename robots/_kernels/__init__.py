"""Private numerical kernels of the robots package; the public modules of ``gait_designer.robots`` call them.

Convention, shared by every kernel: **frames on the LAST axis.**  A vector per
frame is an array ``(3, N)``, a rotation per frame ``(3, 3, N)`` and joint
values ``(J, N)``, optionally with leading body axes (``(B, 3, N)``,
``(B, 3, 3, N)``), so that every elementwise operation runs over contiguous
rows of N numbers.  The public functions take and return frames first
(``(N, ...)``) and convert at their boundary.  Inside the Newton–Euler
recursion (:mod:`.newton_euler`) vectors of every body are stored component
first, ``(3, B, N)`` (its ``*_all`` functions).

Modules:

* :mod:`.stacked` — 3-vector and 3×3 algebra on stacks of frames, scratch workspaces;
* :mod:`.finite_differences` — the project's one stencil for d/dt and d²/dt²;
* :mod:`.tree` — the kinematic tree of a pinocchio model as arrays, input checks;
* :mod:`.forward` — forward kinematics, centres of mass, body angular rates;
* :mod:`.link_terms` — per-link terms of the ZMP (Kurazume Eqs. 7–8);
* :mod:`.newton_euler` — the batched recursive Newton–Euler passes;
* :mod:`.walk_dynamics` — inverse dynamics of a walk with the ground's wrench on the soles;
* :mod:`.knee` — KSI and KTI from poses and link terms;
* :mod:`.leg_geometry`, :mod:`.leg_analytic`, :mod:`.leg_numeric` — the leg IK solvers.
* :mod:`.compiled`, :mod:`.jit`, :mod:`.compiled_leg`, :mod:`.compiled_zmp` — the analytic leg IK and the
  multi-body ZMP compiled by numba (used once loaded; the numpy kernels above stay the reference).

Nothing here is public API: names and signatures may change with the callers.
"""
