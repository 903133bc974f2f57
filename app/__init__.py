"""The DecARt explorer: a FastAPI server (REST API, landing page) and a viser 3D scene, in one process.

``decart serve`` builds the app with :func:`app.main.create_app`. The app holds
no mathematics: every number it shows comes from a call into :mod:`decart_kin`.
"""
