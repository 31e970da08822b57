"""The one set of controller gains for every controller and every case (docs/control_law.md)."""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np


@dataclass(frozen=True)
class ControllerGains:
    """Gains of the task hierarchy; one instance serves all three controllers.

    The order of the fields is the order of the generated functions' ``gains`` input.
    """

    # Task feedback: x'_cmd = x'_des + K (x_des - x), one K for every task and controller. Chosen
    # as 2 1/s for the earlier soft servo model (it lost stability on three feet between 4 and
    # 5 1/s) and kept for the stiff default after a sweep of K for every controller alike
    # (python -m wbj.experiments.mechanisms gain, results/feedback_gain.md): on the stiff model
    # the first failure is centering falling in case 1 at K = 16, and case 3 degrades for every
    # controller at K = 32 (the swing loop nearing the 100 rad/s servo), so K = 2 has a margin of
    # 8. A larger K lowers the COM-case errors of every controller (case 1 at K = 8: hybrid 0.78,
    # partial IK 0.73 mm, against 1.15 and 0.75 at K = 2); K = 2 is kept, not tuned, so that the
    # comparison stays one of the controllers' own maps, with feedback for the slow drift only.
    K_com: float = 2.0  # [1/s] COM position feedback
    K_swing: float = 2.0  # [1/s] swing-foot position feedback
    K_rot: float = 2.0  # [1/s] body-orientation feedback of partial IK
    # [1/s] workspace centering, q'_ref = -k (q_a - q_0); chosen (studies/centering_gain.toml)
    k_center: float = 5.0
    lam: float = 1e-2  # [m/rad] largest damping of the task pseudo-inverses J^T (J J^T + l^2 I)^-1
    sigma_sing: float = 1e-2  # [m/rad] damping starts as J's smallest singular value drops below
    d_lim: float = 0.15  # [rad] width of the zone next to a joint limit where its task is active
    k_lim: float = 10.0  # [1/s] joint-limit task: velocity back into the free zone
    lam_lim: float = 0.1  # [-] damping of the joint-limit task's pseudo-inverse

    def as_array(self) -> np.ndarray:
        """The gains as the (9,) vector the generated functions take."""
        values = np.array(astuple(self), dtype=float)
        if not np.all(np.isfinite(values)):
            raise ValueError(f"controller gains must be finite, got {self}")
        return values


DEFAULT_GAINS = ControllerGains()
