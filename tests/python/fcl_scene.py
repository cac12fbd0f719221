"""python-fcl objects of tetherplan geometry, built one way for every reference that uses them
(test_crosscheck_fcl.py, and ompl_reference.py in its own process): world-frame meshes,
identity transforms."""

from __future__ import annotations

import fcl
import numpy as np


def mesh_object(vertices: np.ndarray, triangles: np.ndarray) -> fcl.CollisionObject:
    """A triangle mesh as an ``fcl.BVHModel`` (exact triangle tests, no GJK)."""
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(triangles))
    model.addSubModel(vertices, triangles)
    model.endModel()
    return fcl.CollisionObject(model, fcl.Transform())


def convex_object(vertices: np.ndarray, triangles: np.ndarray) -> fcl.CollisionObject:
    """A convex mesh (the V body) as an ``fcl.Convex``, faces encoded ``[3, i, j, k, ...]``."""
    faces = np.column_stack([np.full(len(triangles), 3), triangles]).ravel()
    return fcl.CollisionObject(fcl.Convex(vertices, len(triangles), faces), fcl.Transform())


def obstacles(scene) -> tuple:
    """``(one fcl object of every obstacle mesh of the scene, their vertices (V, 3))``."""
    meshes = scene.obstacle_meshes()
    vertices = np.concatenate([v for v, _ in meshes])
    offsets = np.cumsum([0] + [len(v) for v, _ in meshes])[:-1]
    triangles = np.concatenate([t + o for (_, t), o in zip(meshes, offsets, strict=True)])
    return mesh_object(vertices, triangles), vertices
