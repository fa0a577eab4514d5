// The UsdPreviewSurface preview's vertex stage: the Blinn-Phong preview's (world-space positions,
// normals through the normal matrix, tangents); usdsurface.frag lights per pixel.
#include "preview.vert"
