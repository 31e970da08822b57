"""Symbolic derivations of the paper's Jacobians and their code generation into ``wbj/generated/``.

Modules, in the order of the paper:

- :mod:`derivations.legs` — sympy: single-leg forward kinematics ``FP_L,i(q_i)``, ``J_leg,i``, the
  body-frame COM ``X_ML(q_a)`` and ``∂X_ML/∂q_a``, leg lengths and their gradients (eq. 8–9);
  and ``general_leg``, the same chain with every number a symbol, for any robot of
  :mod:`wbj.robots` (built at run time, into the compile cache, never into ``wbj/generated/``);
- :mod:`derivations.wholebody` — the whole-body Jacobians (eq. 10, 12, 14, 16), assembled from the
  sympy expressions as CasADi graphs for every stance set;
- :mod:`derivations.controllers` — one controller tick (eq. 2–3, 17 and the joint-limit task) as one
  CasADi function per controller and stance set (``docs/control_law.md``);
- :mod:`derivations.codegen` — writes ``wbj/generated/`` deterministically;
- :mod:`derivations.urdf`, :mod:`derivations.mjcf` — write ``wbj/assets/littledog*.urdf`` and
  ``littledog*.xml`` from :mod:`wbj.model`, and any robot's simulation URDF and MJCF from its
  :class:`wbj.robots.Robot` (``robot_urdf_text``, ``robot_mjcf_text``);
- :mod:`derivations.robot_code` — any robot's CasADi code (C, header, manifest), for
  ``python -m derivations --robot`` and for :mod:`wbj.robots.code` (the compile cache, on first
  use);
- :mod:`derivations.robot_files` — one robot's code and models into a folder, and the engines'
  view of them (``load_in_engines``).

Run ``python -m derivations`` to regenerate LittleDog's committed files, ``python -m derivations
--robot NAME_OR_PATH [--out DIR]`` to write one robot's.
"""
