"""basepos: where a mobile painting robot should stand (docs/python.md). The planner's commands
are the compiled module's (`basepos.basepos`, re-exported here); `basepos.study` plans many
booth variants with any executor (docs/python.md, "Studies")."""

from .basepos import *  # noqa: F401,F403
from .basepos import __all__ as _compiled, __version__  # noqa: F401
from . import study

__all__ = [*_compiled, "study"]
