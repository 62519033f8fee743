#pragma once
// The OpenGL 3.3 core functions the viewer uses, loaded through glfwGetProcAddress (no vendored
// loader). Each name is a macro for a pointer so that the system libGL's symbols never clash.
#include <GL/glcorearb.h>

#define COME_GL_FUNCTIONS(X)                                       \
    X(PFNGLCLEARPROC, glClear)                                     \
    X(PFNGLCLEARCOLORPROC, glClearColor)                           \
    X(PFNGLVIEWPORTPROC, glViewport)                               \
    X(PFNGLENABLEPROC, glEnable)                                   \
    X(PFNGLDISABLEPROC, glDisable)                                 \
    X(PFNGLBLENDFUNCPROC, glBlendFunc)                             \
    X(PFNGLDEPTHMASKPROC, glDepthMask)                             \
    X(PFNGLLINEWIDTHPROC, glLineWidth)                             \
    X(PFNGLGETERRORPROC, glGetError)                               \
    X(PFNGLGETSTRINGPROC, glGetString)                             \
    X(PFNGLFINISHPROC, glFinish)                                   \
    X(PFNGLREADPIXELSPROC, glReadPixels)                           \
    X(PFNGLREADBUFFERPROC, glReadBuffer)                           \
    X(PFNGLPIXELSTOREIPROC, glPixelStorei)                         \
    X(PFNGLDRAWARRAYSPROC, glDrawArrays)                           \
    X(PFNGLDRAWELEMENTSPROC, glDrawElements)                       \
    X(PFNGLGENBUFFERSPROC, glGenBuffers)                           \
    X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                     \
    X(PFNGLBINDBUFFERPROC, glBindBuffer)                           \
    X(PFNGLBUFFERDATAPROC, glBufferData)                           \
    X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                 \
    X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)           \
    X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                 \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray) \
    X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)         \
    X(PFNGLVERTEXATTRIBIPOINTERPROC, glVertexAttribIPointer)       \
    X(PFNGLGENTEXTURESPROC, glGenTextures)                         \
    X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                   \
    X(PFNGLBINDTEXTUREPROC, glBindTexture)                         \
    X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                     \
    X(PFNGLTEXBUFFERPROC, glTexBuffer)                             \
    X(PFNGLCREATESHADERPROC, glCreateShader)                       \
    X(PFNGLDELETESHADERPROC, glDeleteShader)                       \
    X(PFNGLSHADERSOURCEPROC, glShaderSource)                       \
    X(PFNGLCOMPILESHADERPROC, glCompileShader)                     \
    X(PFNGLGETSHADERIVPROC, glGetShaderiv)                         \
    X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)               \
    X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                     \
    X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                     \
    X(PFNGLATTACHSHADERPROC, glAttachShader)                       \
    X(PFNGLLINKPROGRAMPROC, glLinkProgram)                         \
    X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                       \
    X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)             \
    X(PFNGLUSEPROGRAMPROC, glUseProgram)                           \
    X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)           \
    X(PFNGLUNIFORM1IPROC, glUniform1i)                             \
    X(PFNGLUNIFORM1FPROC, glUniform1f)                             \
    X(PFNGLUNIFORM3FVPROC, glUniform3fv)                           \
    X(PFNGLUNIFORM4FVPROC, glUniform4fv)                           \
    X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)

#define COME_GL_DECLARE(type, name) extern type come_##name;
COME_GL_FUNCTIONS(COME_GL_DECLARE)
#undef COME_GL_DECLARE

#define glClear come_glClear
#define glClearColor come_glClearColor
#define glViewport come_glViewport
#define glEnable come_glEnable
#define glDisable come_glDisable
#define glBlendFunc come_glBlendFunc
#define glDepthMask come_glDepthMask
#define glLineWidth come_glLineWidth
#define glGetError come_glGetError
#define glGetString come_glGetString
#define glFinish come_glFinish
#define glReadPixels come_glReadPixels
#define glReadBuffer come_glReadBuffer
#define glPixelStorei come_glPixelStorei
#define glDrawArrays come_glDrawArrays
#define glDrawElements come_glDrawElements
#define glGenBuffers come_glGenBuffers
#define glDeleteBuffers come_glDeleteBuffers
#define glBindBuffer come_glBindBuffer
#define glBufferData come_glBufferData
#define glGenVertexArrays come_glGenVertexArrays
#define glDeleteVertexArrays come_glDeleteVertexArrays
#define glBindVertexArray come_glBindVertexArray
#define glEnableVertexAttribArray come_glEnableVertexAttribArray
#define glVertexAttribPointer come_glVertexAttribPointer
#define glVertexAttribIPointer come_glVertexAttribIPointer
#define glGenTextures come_glGenTextures
#define glDeleteTextures come_glDeleteTextures
#define glBindTexture come_glBindTexture
#define glActiveTexture come_glActiveTexture
#define glTexBuffer come_glTexBuffer
#define glCreateShader come_glCreateShader
#define glDeleteShader come_glDeleteShader
#define glShaderSource come_glShaderSource
#define glCompileShader come_glCompileShader
#define glGetShaderiv come_glGetShaderiv
#define glGetShaderInfoLog come_glGetShaderInfoLog
#define glCreateProgram come_glCreateProgram
#define glDeleteProgram come_glDeleteProgram
#define glAttachShader come_glAttachShader
#define glLinkProgram come_glLinkProgram
#define glGetProgramiv come_glGetProgramiv
#define glGetProgramInfoLog come_glGetProgramInfoLog
#define glUseProgram come_glUseProgram
#define glGetUniformLocation come_glGetUniformLocation
#define glUniform1i come_glUniform1i
#define glUniform1f come_glUniform1f
#define glUniform3fv come_glUniform3fv
#define glUniform4fv come_glUniform4fv
#define glUniformMatrix4fv come_glUniformMatrix4fv

namespace come::gl {
// Loads every function above from the current context; throws std::runtime_error naming the
// first one missing (a context older than 3.3).
void loadFunctions();
}  // namespace come::gl
