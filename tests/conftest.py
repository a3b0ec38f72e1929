import os

# Headless rendering everywhere (CI has Mesa EGL and no display).
os.environ.setdefault("MUJOCO_GL", "egl")
