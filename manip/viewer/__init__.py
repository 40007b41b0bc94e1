"""MeshCat in the browser (:mod:`.viewer`): its loopback server (:mod:`.server`), drawing helpers
(:mod:`.drawing`), the teach page (:mod:`.teach`) and matplotlib figures (:mod:`.plot`)."""

from .viewer import (
    Viewer,
)

__all__ = [
    "Viewer",
]
