"""Human → robot mapping: direct joint mapping, fingertip agreement and tuning."""

from graspsim.mapping.joints import JointMapping, compile_mapping

__all__ = ["JointMapping", "compile_mapping"]
