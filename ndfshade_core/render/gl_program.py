"""GLSL program compilation, linking and introspection with raw OpenGL calls.

PyOpenGL's `compileProgram` validates against the current state (two sampler types on one
unit fail) and pyrender's `set_uniform` swallows errors, so programs are linked here and
uniform locations are checked (PyOpenGL 3.1.0, pyrender 0.1.45). Needs a current GL context.
"""

from __future__ import annotations

import ctypes

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split
from OpenGL import GL


class GLShaderError(RuntimeError):
    """A shader failed to compile or link; the message carries the driver's log."""


def compile_shader(source: str, stage: str) -> int:
    """Compile one stage ("vertex" or "fragment"); raises GLShaderError with the log."""
    kind = {"vertex": GL.GL_VERTEX_SHADER, "fragment": GL.GL_FRAGMENT_SHADER}[stage]
    shader = GL.glCreateShader(kind)
    GL.glShaderSource(shader, source)
    GL.glCompileShader(shader)
    if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
        log = _text(GL.glGetShaderInfoLog(shader))
        GL.glDeleteShader(shader)
        raise GLShaderError(f"{stage} shader failed to compile:\n{log}")
    return shader


def link_program(vertex_source: str, fragment_source: str) -> int:
    """Compile and link a program (no validation step); returns the program id."""
    shaders = [compile_shader(vertex_source, "vertex")]
    try:
        shaders.append(compile_shader(fragment_source, "fragment"))
        program = GL.glCreateProgram()
        for shader in shaders:
            GL.glAttachShader(program, shader)
        GL.glLinkProgram(program)
        if not GL.glGetProgramiv(program, GL.GL_LINK_STATUS):
            log = _text(GL.glGetProgramInfoLog(program))
            GL.glDeleteProgram(program)
            raise GLShaderError(f"program failed to link:\n{log}")
    finally:
        for shader in shaders:
            GL.glDeleteShader(shader)
    return program


def active_attributes(program: int) -> dict[str, int]:
    """Vertex attributes the linked program really reads, with their locations."""
    count = GL.glGetProgramiv(program, GL.GL_ACTIVE_ATTRIBUTES)
    names = [_attribute_name(program, i) for i in range(count)]
    return {name: GL.glGetAttribLocation(program, name) for name in names}


def active_uniforms(program: int) -> set[str]:
    """Names of the uniforms the linked program really reads (arrays as `name[0]`)."""
    count = GL.glGetProgramiv(program, GL.GL_ACTIVE_UNIFORMS)
    return {_text(GL.glGetActiveUniform(program, i)[0]) for i in range(count)}


def uniform_location(program: int, name: str) -> int:
    """Location of a uniform the program must read; a missing one is a bug, not a no-op."""
    location = GL.glGetUniformLocation(program, name)
    if location == -1:
        raise GLShaderError(f"uniform {name!r} is not active in the program")
    return location


def _attribute_name(program: int, index: int) -> str:
    """Name of an active attribute (PyOpenGL 3.1.0 wants the raw 7-argument call here)."""
    name = ctypes.create_string_buffer(_NAME_BUFFER)
    length, size, kind = GL.GLsizei(0), GL.GLint(0), GL.GLenum(0)
    GL.glGetActiveAttrib(program, index, _NAME_BUFFER, length, size, kind, name)
    return name.value.decode("ascii")


_NAME_BUFFER = 256


def _text(value: bytes | str) -> str:
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else value
