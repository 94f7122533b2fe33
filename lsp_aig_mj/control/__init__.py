"""Path tracking (regulated pure pursuit), stuck detection and recovery."""

from lsp_aig_mj.control.pure_pursuit import (
    PurePursuitConfig,
    RegulatedPurePursuit,
    resample_path,
)
from lsp_aig_mj.control.recovery import (
    Recovery,
    RecoveryCommand,
    RecoveryConfig,
    RecoveryPhase,
    StuckDetector,
    Supervisor,
)

__all__ = [
    "PurePursuitConfig",
    "Recovery",
    "RecoveryCommand",
    "RecoveryConfig",
    "RecoveryPhase",
    "RegulatedPurePursuit",
    "StuckDetector",
    "Supervisor",
    "resample_path",
]
