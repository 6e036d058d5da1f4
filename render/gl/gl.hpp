// The one place render/ includes OpenGL: core-profile entry points are
// declared by <GL/glext.h> and resolved by linking libOSMesa (never also -lGL:
// with both, gl* calls go to a library with no current context).
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
