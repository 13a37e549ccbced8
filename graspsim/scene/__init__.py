"""Object library: object specs (YAML) → validated ObjectSpec, generated URDF, mesh import.

Model description only: nothing here imports pybullet (decomposition and rendering live in
``graspsim.sim``). Object frame: origin at the centre of mass.
"""

from graspsim.scene.spec import ObjectSpec, list_objects, load_object

__all__ = ["ObjectSpec", "list_objects", "load_object"]
