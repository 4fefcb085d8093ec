"""Code shared by the AUV formation packages."""
