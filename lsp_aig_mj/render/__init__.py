"""Offscreen frames of a running sim (MUJOCO_GL=egl or osmesa) and trajectory plots."""

from lsp_aig_mj.render.offscreen import TopDownRenderer, select_backend

__all__ = ["TopDownRenderer", "select_backend"]
