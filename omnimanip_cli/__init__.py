"""omnimanip: OmniManip (CVPR 2025) as a command-line toolchain of stage-wise artifacts."""

__version__ = "0.1.0"
