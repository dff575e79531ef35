#pragma once
// lfd's OpenGL extension for programs that know they may run on a light field display
// (docs/gl.md "Hints"). Under `lfd gl run` the GLX extension string carries
// "GLX_LFD_display_hints" and glXGetProcAddress returns these functions; without the wrapper
// the extension is absent, so a program checks the string before fetching them — and a program
// that does not know them runs unchanged either way.
//
//   if (strstr(glXQueryExtensionsString(dpy, screen), "GLX_LFD_display_hints")) {
//     auto central = (PFNGLLFDCENTRALDISTANCELFDPROC)glXGetProcAddressARB((const GLubyte*)"glLfdCentralDistanceLFD");
//     central(40.0);  // the model's centre is 40 units in front of the eye
//   }

#include <GL/gl.h>

#define GLX_LFD_display_hints 1

#ifdef __cplusplus
extern "C" {
#endif

// The distance from the program's viewpoint to the centre of what it shows, in its eye-space
// units: that plane is put on the screen (thesis 2.6's semantic hint). It holds from this frame
// on, until set again; ≤ 0 returns to the default (the centre of what the frame draws).
typedef void (*PFNGLLFDCENTRALDISTANCELFDPROC)(GLdouble distance);

#ifdef __cplusplus
}
#endif
