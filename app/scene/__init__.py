"""The viser 3D scene: one :class:`~app.scene.session.Session` per browser tab, built in ``on_client_connect``."""
