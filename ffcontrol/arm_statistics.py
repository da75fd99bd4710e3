"""What an arm's plan reports about its cascade, as typed records.

:class:`ArmStats` is the ``stats`` of an :class:`ffcontrol.arm.ArmPlan`; :meth:`ArmStats.to_dict` is the
arm's part of ``summary.json`` (the beam's part is its own :class:`ffcontrol.statistics.ContinuumStats`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass
class SingularityMargin:
    """How close the links come to a stretched or folded pose.

    Parameters
    ----------
    value : float
        The least ``|sin q2|`` along the path.
    t : float
        When it occurs [s].
    limit : float
        The least a plan may have (``arm.singular_margin``).
    """

    value: float
    t: float
    limit: float


@dataclass
class ArmStats:
    """The cascade and the checks of an arm plan.

    Parameters
    ----------
    runtime_s : float
        Wall time of the whole plan [s].
    clamp_s, beam_s, rigid_s : float
        Wall time of the clamp's angle at rest, of the beam's plan, and of the rigid links' inverse
        kinematics and dynamics [s].
    clamp_angle_at_rest_rad : float
        Angle of the clamp C that holds the tool at its start orientation at rest [rad].
    elbow : str
        Branch of the inverse kinematics (``up`` or ``down``).
    ik_residual_max_m : float
        Largest ``|F(q) - gamma_C|`` of the inverse kinematics [m].
    min_abs_sin_q2 : SingularityMargin
        The least ``|sin q2|`` along the path.
    peak_torque_Nm : dict
        Largest ``|m|`` of each motor torque, by name (``m_A``, ``m_B``, ``m_C``) [N m].
    accelerations : str
        How the joint accelerations were obtained.
    """

    runtime_s: float
    clamp_s: float
    beam_s: float
    rigid_s: float
    clamp_angle_at_rest_rad: float
    elbow: str
    ik_residual_max_m: float
    min_abs_sin_q2: SingularityMargin
    peak_torque_Nm: dict
    accelerations: str

    def to_dict(self):
        """The record as ``summary.json`` holds it.

        Returns
        -------
        dict
        """
        return asdict(self)
