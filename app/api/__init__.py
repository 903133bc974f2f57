"""REST API: one router per resource, thin routes calling :mod:`decart_kin`."""

from fastapi import APIRouter

from . import design, fast, health, kinematics, model, poses, rods, scene, urdf, walk

router = APIRouter(prefix="/api")
for _module in (health, kinematics, rods, poses, design, urdf, model, fast, walk, scene):
    router.include_router(_module.router)

__all__ = ["router"]
