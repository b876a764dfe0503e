# GLSL sources are compiled to SPIR-V here once the renderer exists (editor issue).
