"""The web teach pendant, on viser: the only part of pendant that imports viser.

``pendant serve`` runs :func:`serve_main`; tests build a :class:`PendantApp` on their own
``viser.ViserServer(host="127.0.0.1", port=0)``.
"""

from .app import PendantApp, serve_main

__all__ = ["PendantApp", "serve_main"]
