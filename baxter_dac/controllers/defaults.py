"""Default gains of the model-based baselines (light: no model import), declared once for laws and parameters.

The ``tde.*`` and ``ctc.*`` parameter declarations (:mod:`baxter_dac.params`) and the laws
(:mod:`~baxter_dac.controllers.tde`, :mod:`~baxter_dac.controllers.ctc`) take them from here.
"""

from __future__ import annotations

#: [rad/s] natural frequency of TDE's desired error dynamics (see controllers/tde.py).
TDE_OMEGA_N = 7.0
#: TDE error-dynamics gains, critically damped: K_P = ωn² [1/s²], K_D = 2ωn [1/s].
TDE_KP = TDE_OMEGA_N**2
TDE_KD = 2.0 * TDE_OMEGA_N
#: Scale c of diag(M(q0)) used as TDE's M̄ (see controllers/tde.py).
MBAR_SCALE = 0.17
#: [rad/s] closed-loop natural frequency of the CTC error dynamics (critically damped).
CTC_OMEGA_N = 20.0
#: CTC gains: K_P = ωn² [1/s²], K_D = 2·ζ·ωn [1/s] with ζ = 1.
CTC_KP = CTC_OMEGA_N**2
CTC_KD = 2.0 * CTC_OMEGA_N
