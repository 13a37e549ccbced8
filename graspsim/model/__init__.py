"""Model code shared by hands/ and scene/: YAML fields, geometry, transforms, URDF (no sim)."""
