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
- :mod:`derivations.urdf` — writes ``wbj/assets/littledog.urdf`` from :mod:`wbj.model`.

Run ``python -m derivations`` to regenerate everything.
"""
