"""The OpenGL preview renderer (moderngl): headless on EGL, unchanged on a real GPU.

``GLRenderer.render(...)`` returns a float32 (size, size, 4) array: linear,
premultiplied RGBA, alpha = coverage x opacity, row 0 at the top, background
transparent black.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.mtl import statements as st
from mtlstudio.preview import features as ft
from mtlstudio.preview.caches import ObjectCache
from mtlstudio.preview.programs import ProgramCache
from mtlstudio.preview.scene import BACKGROUND_LOD, DIRECTIONAL, MAX_LIGHTS_PER_TYPE, POINT, SPOT
from mtlstudio.preview.surface import WRAP_CODES, SurfaceInputs, neutral_input, surface_features
from mtlstudio.preview.textures import TextureImage, TextureLoader, fallback, missing, neutral_texel
from mtlstudio.previewsurface import DEFAULTS as SURFACE_DEFAULTS
from mtlstudio.previewsurface import TEXTURED as SURFACE_TEXTURED
from mtlstudio.preview.transforms import normal_matrix, safe_unit, scale_matrix

GL_SRGB8_ALPHA8 = 0x8C43
GL_RGBA8 = 0x8058
GL_RGBA32F = 0x8814



@st.per_table
def map_units(rows) -> dict:
    """map -> (texture unit, uniform suffix): the statement table's preview column."""
    return {r.keyword: (r.preview.unit, r.preview.sampler) for r in rows if r.preview is not None and r.preview.feature}


@st.per_table
def value_uniforms(rows) -> dict:
    """uniform -> PreviewMaterial field, for every value the preview reads."""
    return {r.preview.uniform: r.preview.field for r in rows if r.preview is not None and r.preview.uniform}


def create_context(standalone: bool = True):
    """A GL 3.3+ context: EGL when headless (Mesa llvmpipe in CI), else the platform default."""
    import moderngl

    errors = []
    for kwargs in ({"backend": "egl"}, {}):
        try:
            return moderngl.create_context(standalone=standalone, require=330, **kwargs)
        except Exception as e:  # no EGL: try the default backend
            errors.append(f"{kwargs or 'default'}: {e}")
    raise RuntimeError("no OpenGL 3.3 context could be created (" + "; ".join(errors) + ")")


def _light_arrays(lights):
    out = {}
    by_type = {t: [lt for lt in lights if lt.type == t] for t in (DIRECTIONAL, POINT, SPOT)}
    for t, ls in by_type.items():
        if len(ls) > MAX_LIGHTS_PER_TYPE:
            raise ValueError(f"at most {MAX_LIGHTS_PER_TYPE} {t} lights, got {len(ls)}")
    def arr(rows, width=3):
        a = np.zeros((MAX_LIGHTS_PER_TYPE, width))
        if rows:
            a[: len(rows)] = rows
        return a

    d = by_type[DIRECTIONAL]
    out["u_dir_L"] = arr([safe_unit(lt.vector) for lt in d])
    out["u_dir_Id"] = arr([lt.Id for lt in d])
    out["u_dir_Is"] = arr([lt.Is for lt in d])
    p = by_type[POINT]
    out["u_point_P"] = arr([lt.vector for lt in p])
    out["u_point_Id"] = arr([lt.Id for lt in p])
    out["u_point_Is"] = arr([lt.Is for lt in p])
    out["u_point_att"] = arr([lt.attenuation for lt in p])
    s = by_type[SPOT]
    out["u_spot_P"] = arr([lt.vector for lt in s])
    out["u_spot_D"] = arr([safe_unit(lt.spot_dir) for lt in s])
    out["u_spot_Id"] = arr([lt.Id for lt in s])
    out["u_spot_Is"] = arr([lt.Is for lt in s])
    out["u_spot_att"] = arr([lt.attenuation for lt in s])
    out["u_spot_cos"] = arr([(math.cos(math.radians(lt.inner_deg)), math.cos(math.radians(lt.outer_deg)))
                             for lt in s], 2)
    out["u_num_dir"], out["u_num_point"], out["u_num_spot"] = len(d), len(p), len(s)
    return out


class GLRenderer:
    """One GL context, its program cache, textures and meshes; reuse it for many renders."""

    def __init__(self, ctx=None, *, cpu_mipmaps: bool = True):
        from mtlstudio.preview.mipmaps import LevelUploader

        self.ctx = ctx or create_context()
        # 8-bit textures get mipmap chains made on the CPU where the extension was built (see mipmaps.py)
        self._levels = LevelUploader() if cpu_mipmaps else None
        self.programs = ProgramCache(self.ctx)
        # one typed cache per kind of resource (caches.py): keyed by the objects they were made for
        self._textures = ObjectCache("textures")  # (image; srgb, clamp, filtering) -> texture
        self._vaos = ObjectCache("vertex arrays")  # (program, mesh) -> vertex array
        self._buffers = ObjectCache("mesh buffers")  # (mesh; tangents) -> (vertex buffer, index buffer)
        self._flat_meshes = ObjectCache("flat meshes")  # (mesh) -> its flat-shaded copy
        self._members_of = ObjectCache("program members")  # (program) -> {name: uniform or attribute}
        self._fbos: dict = {}  # (size, samples) -> framebuffers
        self._neutral: dict = {}  # map -> its 1 x 1 neutral texture
        self._environments = None  # env_gpu.EnvironmentTextures, made when a scene first has one
        self.warnings: list[str] = []
        self.target = None  # the framebuffer of the last render

    # -- resources --------------------------------------------------------
    def _mesh_buffers(self, mesh, tangents: bool):
        hit = self._buffers.get((mesh,), (tangents,))
        if hit is None:
            vbo = self.ctx.buffer(mesh.interleaved(tangents))
            ibo = self.ctx.buffer(np.ascontiguousarray(mesh.indices, np.uint32))
            hit = self._buffers.put((mesh,), (tangents,), (vbo, ibo))
        return hit

    def _vao(self, prog, mesh):
        vao = self._vaos.get((prog, mesh))
        if vao is None:
            # only programs with normal or bump maps read the tangents: others skip computing them
            vbo, ibo = self._mesh_buffers(mesh, "in_tangent" in self._members(prog))
            vao = self._vaos.put((prog, mesh), (), self.ctx.vertex_array(
                prog, [(vbo, "3f 3f 2f 4f", "in_position", "in_normal", "in_uv", "in_tangent")], ibo, skip_errors=True))
        return vao

    def texture(self, image: TextureImage, srgb: bool, clamp: bool, filtering: str = "trilinear"):
        hit = self._textures.get((image,), (srgb, clamp, filtering))
        if hit is not None:
            return hit
        import moderngl

        h, w = image.pixels.shape[:2]
        px = image.pixels
        data = None
        if image.is_float or (px.dtype != np.uint8 and not srgb):
            tex = self.ctx.texture((w, h), 4, np.ascontiguousarray(px, np.float32).tobytes(), dtype="f4",
                                   internal_format=GL_RGBA32F)
        else:
            data = np.ascontiguousarray(px if px.dtype == np.uint8 else
                                        np.clip(np.rint(px * 255.0), 0, 255).astype(np.uint8))
            fmt = GL_SRGB8_ALPHA8 if srgb else GL_RGBA8
            tex = self.ctx.texture((w, h), 4, data, internal_format=fmt)
        clamp_s, clamp_t = clamp if isinstance(clamp, tuple) else (clamp, clamp)
        tex.repeat_x, tex.repeat_y = not clamp_s, not clamp_t
        if filtering == "nearest":
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        elif filtering == "bilinear":
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        else:
            if data is None or self._levels is None or not self._levels.upload(tex, fmt, data, w, h, srgb):
                tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        return self._textures.put((image,), (srgb, clamp, filtering), tex)

    def _neutral_texture(self, key):
        tex = self._neutral.get(key)
        if tex is None:
            value = np.array(neutral_texel(key), np.float32)
            tex = self.ctx.texture((1, 1), 4, value.tobytes(), dtype="f4", internal_format=GL_RGBA32F)
            self._neutral[key] = tex
        return tex

    def _fbo(self, size, samples):
        """(draw framebuffer, framebuffer to read): float32 colour; with MSAA the
        multisampled one is resolved into a texture-backed one (reading float
        renderbuffers directly is refused by some drivers)."""
        key = (size, samples)
        hit = self._fbos.get(key)
        if hit is None:
            ctx = self.ctx
            try:
                target = ctx.framebuffer(ctx.texture((size, size), 4, dtype="f4"),
                                         ctx.depth_renderbuffer((size, size)) if samples == 1 else None)
                draw = target
                if samples > 1:
                    draw = ctx.framebuffer(ctx.renderbuffer((size, size), 4, samples=samples, dtype="f4"),
                                           ctx.depth_renderbuffer((size, size), samples=samples))
            except Exception as e:  # (moderngl's Error: an incomplete framebuffer, out of GPU memory)
                gib = size * size * 20 * samples / 2 ** 30
                raise ValueError(f"a {size} x {size} image{f' with {samples} samples' if samples > 1 else ''} is more "
                                 f"than this GPU can draw at once (about {gib:.1f} GiB of float framebuffer; "
                                 f"{str(e).strip() or type(e).__name__}): use a smaller --size") from None
            hit = self._fbos[key] = (draw, target)
        return hit

    # -- rendering ----------------------------------------------------------
    def features_for(self, mat, scene, settings) -> frozenset:
        if isinstance(mat, SurfaceInputs):
            return surface_features(mat, scene.lights, settings, scene.environment)
        return ft.scene_features(mat, scene.lights, scene.ambient, settings, environment=scene.environment,
                                 ambient_env=scene.ambient_env)

    def render(self, mat, scene, mesh, settings, textures: TextureLoader | None = None, *,
               all_features=False, read=True) -> np.ndarray | None:
        """Render ``mat`` (a ``PreviewMaterial``) on ``mesh`` and read the image back.
        ``self.warnings`` then holds this render's warnings (missing textures...).  With
        ``read=False`` the frame is drawn but not read back or waited for (``self.target`` holds it,
        for a GUI that shows the texture; call ``ctx.finish()`` to time it)."""
        return self.render_parts([(mat, mesh)], scene, settings, textures, all_features=all_features, read=read)

    def render_parts(self, parts, scene, settings, textures: TextureLoader | None = None, *,
                     all_features=False, read=True) -> np.ndarray | None:
        """Render several ``(PreviewMaterial, Mesh)`` parts into one image (a model with its
        materials): opaque parts first, then translucent ones over them.  A part given as
        ``(PreviewMaterial, Mesh, TextureLoader)`` reads its textures through its own loader."""
        self.warnings = []
        with self.ctx:  # make this renderer's context current (there may be others)
            ctx = self.ctx
            samples = max(1, min(int(settings.msaa), ctx.max_samples))
            if samples != settings.msaa and settings.msaa > 1:
                self._warn(f"MSAA {settings.msaa} is not available here; using {samples}")
            fbo, target = self._fbo(settings.size, samples)
            fbo.use()
            ctx.viewport = (0, 0, settings.size, settings.size)
            bg = settings.background
            if isinstance(bg, tuple):
                fbo.clear(*bg, 1.0, depth=1.0)
            else:
                fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
                if bg == "env" and scene.environment is not None:
                    self._draw_background(scene, settings)
            ctx.enable(ctx.DEPTH_TEST)
            # a part may bring its own texture loader (materials of libraries in other folders)
            drawn = [(self.features_for(p[0], scene, settings), p[0], p[1], p[2] if len(p) > 2 else textures)
                     for p in parts]
            drawn.sort(key=lambda d: "HAS_ALPHA" in d[0])  # stable: opaque parts keep their order
            frame = self._frame_uniforms(scene, settings)
            for scene_feats, mat, mesh, loader in drawn:
                self._draw(mat, mesh, frame, settings, loader, scene_feats, all_features, scene)
            if target is not fbo:
                ctx.copy_framebuffer(target, fbo)
            self.target = target
            if not read:  # the caller uses the texture in this context: GL keeps the order, no wait
                return None
            data = target.read(components=4, dtype="f4")
        img = np.frombuffer(data, np.float32).reshape(settings.size, settings.size, 4)
        return np.ascontiguousarray(img[::-1])

    @staticmethod
    def _frame_uniforms(scene, settings) -> dict:
        """The uniforms every part of one frame shares: transforms, camera, ambient, lights."""
        cam = scene.camera
        model = scale_matrix(*settings.scale)
        # matrices transposed: GL reads them column by column
        u = {"u_model": model.T, "u_normal_matrix": normal_matrix(model).T,
             "u_view_proj": cam.view_proj().T,
             "u_camera": cam.position, "u_ambient": scene.ambient}
        u.update(_light_arrays(scene.lights))
        return u

    def _draw(self, mat, mesh, frame, settings, textures, scene_feats, all_features, scene=None):
        if isinstance(mat, SurfaceInputs):
            self._draw_surface(mat, mesh, frame, settings, textures, scene_feats, all_features, scene)
            return
        feats = ft.all_features(settings) if all_features else scene_feats
        prog = self.programs.get("preview", feats)
        vao = self._vao(prog, self._flat_cache(mesh) if settings.shading == "flat" else mesh)
        u = {uniform: getattr(mat, name) for uniform, name in value_uniforms().items()}
        u["u_use_norm"], u["u_use_bump"] = int("HAS_NORM" in scene_feats), int("HAS_BUMP" in scene_feats)
        members = self._members(prog)
        for name, value in frame.items():
            self._set(members, name, value)
        for name, value in u.items():
            self._set(members, name, value)
        self._bind_maps(members, mat, textures, settings.filtering)
        self._bind_environment(members, mat, scene, textures, feats, settings)
        self._submit(vao, "HAS_ALPHA" in feats, mesh.single_sided)

    def _draw_surface(self, surf, mesh, frame, settings, textures, feats, all_features=False, scene=None):
        """One UsdPreviewSurface (``surface.SurfaceInputs``): its values and textures as uniforms.
        ``all_features``: every input through a texture (an untextured one reads a neutral texel
        scaled by 0 with its value as the bias): tests check the variants against it."""
        inputs = dict(surf.textures)
        if all_features:
            feats = feats | {"ALL_INPUTS"} | {f"TEX_{k.upper()}" for k in SURFACE_TEXTURED}
            inputs.update({k: neutral_input(surf, k) for k in SURFACE_TEXTURED if k not in inputs})
        prog = self.programs.get("usdsurface", feats)
        vao = self._vao(prog, self._flat_cache(mesh) if settings.shading == "flat" else mesh)
        members = self._members(prog)
        for name, value in frame.items():
            self._set(members, name, value)
        for key in SURFACE_DEFAULTS:
            self._set(members, f"u_{key}", surf.value(key))
        self._set(members, "u_use_normal", int("normal" in surf.textures))
        for unit, (key, tin) in enumerate(sorted(inputs.items())):
            if tin.path:
                image, warning = textures.load(tin) if textures is not None else (None, f"{key}: no texture loader")
            else:
                image, warning = missing(tin), None  # (its fallback texel; white: the neutral one of all_features)
            if warning:
                self._warn(warning)
            if image is None:
                image = missing(tin)
            self.texture(image, tin.srgb and not image.is_float, tin.gl_clamp, settings.filtering).use(unit)
            if f"u_tex_{key}" in members:
                members[f"u_tex_{key}"].value = unit
            self._set(members, f"u_st_{key}", tin.st_matrix())
            self._set(members, f"u_st_offset_{key}", tin.st_offset)
            self._set(members, f"u_scale_{key}", tin.scale)
            self._set(members, f"u_bias_{key}", tin.bias)
            self._set(members, f"u_ch_{key}", tin.channel_weights())
            self._set(members, f"u_wrap_{key}", tuple(WRAP_CODES[w] for w in tin.wraps))
        self._bind_environment(members, surf, scene, textures, feats, settings)
        self._submit(vao, "HAS_ALPHA" in feats, mesh.single_sided)

    def _bind_environment(self, members, mat, scene, textures, feats, settings) -> None:
        """The scene's environment maps (HAS_ENV, AMBIENT_ENV) and what a reflection shows
        (HAS_REFLECTION: the material's refl maps, else the scene's environment)."""
        if scene is None or not ({"HAS_ENV", "AMBIENT_ENV", "HAS_REFLECTION"} & feats):
            return
        from mtlstudio.preview.env_gpu import EnvironmentTextures
        from mtlstudio.preview.reflmaps import reflection_of, sharpness_roughness

        if self._environments is None:
            self._environments = EnvironmentTextures(self.ctx)
        envs = self._environments
        if scene.environment is not None:
            envs.bind_scene(members, self._set, scene.environment, settings.env_knobs)
        if "HAS_REFLECTION" in feats:
            own, warnings = reflection_of(mat, textures, envs.refl_envs)
            for w in warnings:
                self._warn(w)
            envs.bind_reflection(members, self._set, own or scene.environment, sharpness_roughness(mat.sharpness),
                                 settings.env_knobs)

    def _draw_background(self, scene, settings) -> None:
        """The environment behind everything (``--background env``), at ``BACKGROUND_LOD``."""
        from mtlstudio.preview.env_gpu import EnvironmentTextures

        prog = self.programs.get("background", frozenset({"HAS_ENV"}))
        members = self._members(prog)
        if self._environments is None:
            self._environments = EnvironmentTextures(self.ctx)
        self._environments.bind_scene(members, self._set, scene.environment, settings.env_knobs)
        cam = scene.camera
        vp = cam.view_proj()
        self._set(members, "u_inv_view_proj", np.linalg.inv(vp).T)
        self._set(members, "u_bg_lod", BACKGROUND_LOD)
        vao = self._vaos.get((prog,))
        if vao is None:
            vao = self._vaos.put((prog,), (), self.ctx.vertex_array(prog, []))
        self.ctx.disable(self.ctx.DEPTH_TEST)
        self.ctx.disable(self.ctx.BLEND)
        import moderngl

        vao.render(moderngl.TRIANGLES, vertices=3)

    def _submit(self, vao, alpha: bool, single_sided: bool = False):
        """Draw: opaque as it is; translucent blended (premultiplied), back faces then front faces;
        ``single_sided``: front faces only."""
        import moderngl

        ctx = self.ctx
        if alpha:
            ctx.enable(ctx.BLEND)
            ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
            # back faces first, then front faces: right for convex shapes
            ctx.enable(ctx.CULL_FACE)
            if not single_sided:
                ctx.cull_face = "front"
                vao.render(moderngl.TRIANGLES)
            ctx.cull_face = "back"
            vao.render(moderngl.TRIANGLES)
            ctx.disable(ctx.CULL_FACE)
            ctx.disable(ctx.BLEND)
        else:
            ctx.disable(ctx.BLEND)
            ctx.cull_face = "back"
            (ctx.enable if single_sided else ctx.disable)(ctx.CULL_FACE)
            vao.render(moderngl.TRIANGLES)

    def display_texture(self, *, alpha: bool = True):
        """The last render encoded to an 8-bit sRGB texture on the GPU (for a GUI to show); rows
        bottom-up as GL stores them."""
        self._encode(alpha)
        return self._fbos[("encode", self.target.color_attachments[0].size)][0].color_attachments[0]

    def _encode(self, alpha: bool):
        with self.ctx:
            ctx = self.ctx
            tex = self.target.color_attachments[0]
            size = tex.size
            key = ("encode", size)
            hit = self._fbos.get(key)
            if hit is None:
                hit = self._fbos[key] = (ctx.framebuffer(ctx.texture(size, 4)), ctx.vertex_array(
                    self.programs.get("encode", frozenset()), []))
            fbo, vao = hit
            prog = self.programs.get("encode", frozenset())
            fbo.use()
            ctx.viewport = (0, 0, *size)
            ctx.disable(ctx.DEPTH_TEST)
            ctx.disable(ctx.BLEND)
            tex.use(0)
            prog["u_image"].value = 0
            prog["u_keep_alpha"].value = bool(alpha)
            import moderngl

            vao.render(moderngl.TRIANGLES, vertices=3)
        return fbo, size

    def encoded_framebuffer(self, size: tuple[int, int]):
        """The framebuffer that ``display_texture`` drew into, for a GUI to copy from."""
        return self._fbos[("encode", tuple(size))][0]

    def read_display(self, *, alpha: bool = True) -> np.ndarray:
        """The last render (``render(..., read=False)``) as uint8 sRGB pixels, encoded on the GPU:
        straight alpha (PNG, TIFF) or, with ``alpha=False``, over black (JPEG).  Row 0 at the top."""
        fbo, size = self._encode(alpha)
        with self.ctx:
            data = fbo.read(components=4)
        img = np.frombuffer(data, np.uint8).reshape(size[1], size[0], 4)[::-1]
        return np.ascontiguousarray(img if alpha else img[..., :3])

    def release_textures(self) -> None:
        """Drop every cached texture (a batch moving on to other folders)."""
        with self.ctx:
            for tex in self._textures.clear():
                tex.release()

    def forget(self, mesh) -> None:
        """Release the GPU buffers of a mesh that will not be drawn again (batch jobs)."""
        with self.ctx:
            for vao in self._vaos.forget(mesh):
                vao.release()
            for vbo, ibo in self._buffers.forget(mesh):
                vbo.release()
                ibo.release()
            for flat in self._flat_meshes.forget(mesh):
                self.forget(flat)

    def _flat_cache(self, mesh):
        flat = self._flat_meshes.get((mesh,))
        return flat if flat is not None else self._flat_meshes.put((mesh,), (), mesh.flat())

    def _bind_maps(self, members, mat, textures, filtering):
        for key, (unit, sfx) in map_units().items():
            sampler = f"u_map_{sfx}"
            if sampler not in members:
                continue
            slot = mat.maps.get(key)
            channels = 4
            if slot is None:
                tex = self._neutral_texture(key)
                xf = (1.0, 1.0, 0.0, 0.0)
                weights = (1.0, 0.0, 0.0, 0.0)
                bm = 1.0
            else:
                if textures is None:
                    image, warning = None, f"{key} '{slot.path}': no texture loader; using a fallback"
                else:
                    image, warning = textures.load(slot)
                if warning:
                    self._warn(warning)
                if image is None:
                    image = fallback(key, slot.srgb)
                channels = image.channels
                tex = self.texture(image, slot.srgb and not image.is_float, slot.clamp, filtering)
                xf = (slot.scale[0], slot.scale[1], slot.offset[0], slot.offset[1])
                weights = slot.channel_weights(channels)
                bm = slot.bm
            tex.use(unit)
            members[sampler].value = unit
            self._set(members, f"u_xf_{sfx}", xf)
            self._set(members, f"u_ch_{sfx}", weights)
            self._set(members, f"u_bm_{sfx}", bm)

    def _warn(self, msg):
        if msg not in self.warnings:
            self.warnings.append(msg)

    def _members(self, prog) -> dict:
        """A program's active uniforms and attributes by name (moderngl's ``name in prog`` walks
        them all: a dict built once is far quicker for the dozens of lookups of each draw)."""
        hit = self._members_of.get((prog,))
        return hit if hit is not None else self._members_of.put((prog,), (), {name: prog[name] for name in prog})

    @staticmethod
    def _set(members, name, value):
        u = members.get(name)
        if u is None:
            return
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
            u.value = int(value)
            return
        data = np.ascontiguousarray(value, np.float32).reshape(-1)  # (matrices come column-major)
        n = u.array_length * (u.element_size // 4)  # the driver may keep fewer array elements than declared
        u.write(data[:n].tobytes())

    def release(self):
        with self.ctx:
            for vao in self._vaos.values():
                vao.release()
            if self._environments is not None:
                self._environments.release()
            self.programs.release()
        self.ctx.release()
