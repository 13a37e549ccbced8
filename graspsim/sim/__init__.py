"""Physics: the only package that imports pybullet."""
