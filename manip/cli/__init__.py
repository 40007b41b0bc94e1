"""The ``manip`` command line: the entry point and parser (:mod:`.main`), one module per larger
sub-command (:mod:`.plan`, :mod:`.teach`, :mod:`.workspace`, :mod:`.demo`) and their shared arguments
(:mod:`.args`)."""

from .main import (
    main,
)

__all__ = [
    "main",
]
