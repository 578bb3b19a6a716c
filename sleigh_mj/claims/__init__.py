"""The paper's claims as tests at any parameter point, and the verdicts built on them.

:mod:`.registry` the :class:`Claim` type and the registry (the tests themselves in
``_growth`` and ``_chaos``), and its API is this package's; :mod:`.scrutiny` the
robustness of a verdict, the nearest point where a failing claim holds and misprint
hypotheses; :mod:`.sensitivity` the knife verdict, a full-body comparison held against
the reduced model's own response to its parameters.
"""

from .registry import *  # noqa: F403
from .registry import __all__ as _registry_all

__all__ = [*_registry_all]
