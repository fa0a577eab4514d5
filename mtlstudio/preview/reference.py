"""The float64 reference renderer: the preview's equations in numpy, rasterised in numpy.

Same mesh, camera, lights, shading mode and guards as the GPU path
(``gpu.py``), with every value in float64.  Triangles are rasterised at pixel
centres with perspective-correct interpolation and a depth buffer; MSAA N is
approximated by ceil(sqrt(N))^2 supersampling; textures are sampled
bilinearly from the full-resolution image (no mipmaps); bump derivatives are
forward differences of the triangle's own interpolation (like fine
``dFdx`` / ``dFdy``).  Translucent materials draw back faces, then front
faces over them, as the GPU path does.
"""

from __future__ import annotations

import math

import numpy as np

from mtlstudio.images import srgb_to_linear
from mtlstudio.preview.features import feature_maps
from mtlstudio.preview import environment64 as env64
from mtlstudio.preview import lighting64 as lg
from mtlstudio.preview import surface64 as s64
from mtlstudio.preview.surface import SurfaceInputs, surface_features
from mtlstudio.previewsurface import COLOUR_INPUTS
from mtlstudio.preview.textures import TextureImage, missing
from mtlstudio.preview.scene import BACKGROUND_LOD
from mtlstudio.preview.transforms import normal_matrix, scale_matrix

BUMP_SCALE = 0.05  # as in preview.frag


class _Sampler:
    """Bilinear sampling with repeat or clamp, texel centres at (i + 0.5) / n, like GL."""

    def __init__(self, image: TextureImage, srgb: bool, clamp):
        px = np.asarray(image.pixels, np.float64)
        if not image.is_float:
            # what the GPU's 8-bit texture holds
            px = px / 255.0 if image.pixels.dtype == np.uint8 else np.clip(np.rint(px * 255.0), 0, 255) / 255.0
            if srgb:
                px = np.concatenate([srgb_to_linear(px[..., :3]), px[..., 3:]], axis=-1)
        self.px = px
        # (each axis: repeat, clamp, mirror or black, as UsdUVTexture's wrapS / wrapT; a bool: an MTL's -clamp)
        self.wraps = clamp if isinstance(clamp, tuple) else ("clamp", "clamp") if clamp else ("repeat", "repeat")

    def __call__(self, uv):
        uv = np.asarray(uv, np.float64)
        outside = np.zeros(uv.shape[:-1], bool)
        for axis, mode in enumerate(self.wraps):  # as usdsurface.frag's wrapped_st / inside_st
            if mode == "mirror":
                uv = uv.copy()
                uv[..., axis] = 1.0 - np.abs(np.mod(uv[..., axis], 2.0) - 1.0)
            elif mode == "black":
                outside |= (uv[..., axis] < 0.0) | (uv[..., axis] > 1.0)
        texel = self._bilinear(uv)
        return np.where(outside[..., None], 0.0, texel) if outside.any() else texel

    def _bilinear(self, uv):
        h, w = self.px.shape[:2]
        x = uv[..., 0] * w - 0.5
        y = uv[..., 1] * h - 0.5
        x0 = np.floor(x)
        y0 = np.floor(y)
        fx = (x - x0)[..., None]
        fy = (y - y0)[..., None]
        x0 = x0.astype(np.int64)
        y0 = y0.astype(np.int64)

        def idx(i, n, mode):
            return np.mod(i, n) if mode == "repeat" else np.clip(i, 0, n - 1)

        xa, xb = idx(x0, w, self.wraps[0]), idx(x0 + 1, w, self.wraps[0])
        ya, yb = idx(y0, h, self.wraps[1]), idx(y0 + 1, h, self.wraps[1])
        p = self.px
        return ((p[ya, xa] * (1 - fx) + p[ya, xb] * fx) * (1 - fy) + (p[yb, xa] * (1 - fx) + p[yb, xb] * fx) * fy)


def _rasterize(win, depth, tris, size, keep):
    """Visible (pixel index, triangle, barycentrics) at pixel centres; ``keep`` masks triangles."""
    tri_ids = np.nonzero(keep)[0]
    best_depth = np.full(size * size, np.inf)
    best_tri = np.full(size * size, -1, np.int64)
    best_bary = np.zeros((size * size, 3))
    chunk = 4096
    for start in range(0, len(tri_ids), chunk):
        ids = tri_ids[start:start + chunk]
        v = win[tris[ids]]  # (k, 3, 2)
        lo = np.clip(np.ceil(v.min(axis=1) - 0.5), 0, size - 1).astype(np.int64)
        hi = np.clip(np.floor(v.max(axis=1) - 0.5), 0, size - 1).astype(np.int64)
        nx = hi[:, 0] - lo[:, 0] + 1
        ny = hi[:, 1] - lo[:, 1] + 1
        ok = (nx > 0) & (ny > 0) & (v.max(axis=1)[:, 0] >= 0.5) & (v.max(axis=1)[:, 1] >= 0.5) & \
             (v.min(axis=1)[:, 0] <= size - 0.5) & (v.min(axis=1)[:, 1] <= size - 0.5)
        ids, v, lo, nx, ny = ids[ok], v[ok], lo[ok], nx[ok], ny[ok]
        counts = nx * ny
        if counts.sum() == 0:
            continue
        owner = np.repeat(np.arange(len(ids)), counts)
        local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        px = lo[owner, 0] + local % nx[owner]
        py = lo[owner, 1] + local // nx[owner]
        cx, cy = px + 0.5, py + 0.5
        a, b, c = v[owner, 0], v[owner, 1], v[owner, 2]
        area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        w0 = (b[:, 0] - cx) * (c[:, 1] - cy) - (b[:, 1] - cy) * (c[:, 0] - cx)
        w1 = (c[:, 0] - cx) * (a[:, 1] - cy) - (c[:, 1] - cy) * (a[:, 0] - cx)
        w2 = area - w0 - w1
        with np.errstate(divide="ignore", invalid="ignore"):
            l0, l1, l2 = w0 / area, w1 / area, w2 / area
        inside = (area != 0) & (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
        owner, px, py, l0, l1, l2 = owner[inside], px[inside], py[inside], l0[inside], l1[inside], l2[inside]
        tri = ids[owner]
        z = depth[tris[tri, 0]] * l0 + depth[tris[tri, 1]] * l1 + depth[tris[tri, 2]] * l2
        pix = py * size + px
        order = np.lexsort((z, pix))
        pix, z, tri = pix[order], z[order], tri[order]
        bary = np.stack([l0, l1, l2], axis=1)[order]
        first = np.ones(len(pix), bool)
        first[1:] = pix[1:] != pix[:-1]
        pix, z, tri, bary = pix[first], z[first], tri[first], bary[first]
        better = z < best_depth[pix]
        best_depth[pix[better]] = z[better]
        best_tri[pix[better]] = tri[better]
        best_bary[pix[better]] = bary[better]
    hit = np.nonzero(best_tri >= 0)[0]
    return hit, best_tri[hit], best_bary[hit]


def background(scene, settings, size: int, vp) -> np.ndarray:
    """What is behind the object, (size * size, 4) premultiplied, rows from the bottom: nothing,
    a colour, or the environment along each pixel's view ray at ``BACKGROUND_LOD`` (the same
    prefiltered chain the GPU draws)."""
    bg = settings.background
    out = np.zeros((size * size, 4))
    if isinstance(bg, tuple):
        out[:] = (*bg, 1.0)
    elif bg == "env" and scene.environment is not None:
        from mtlstudio.preview.prefilter import DEFAULT_KNOBS, prefiltered, split_sum

        env = scene.environment
        pref = prefiltered(env, settings.env_knobs or DEFAULT_KNOBS)
        c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
        x, y = np.meshgrid(c, c)
        inv = np.linalg.inv(vp)
        ends = []
        for z in (1.0, -1.0):
            p = np.stack([x.ravel(), y.ravel(), np.full(x.size, z), np.ones(x.size)], axis=1) @ inv.T
            ends.append(p[:, :3] / p[:, 3:4])
        d = lg.safe_normalize(ends[0] - ends[1]) @ env.rotation().T
        n = len(pref.levels)
        out[:, :3] = split_sum(pref, d, BACKGROUND_LOD / max(n - 1, 1)) * env.intensity
        out[:, 3] = 1.0
    return out


#: what the float64 reference holds per pixel at most (its buffers and one shading pass's arrays)
BYTES_PER_PIXEL = 600


def check_memory(size: int) -> None:
    """``ValueError`` when a size x size float64 render would not fit in this machine's memory."""
    import os

    need = size * size * BYTES_PER_PIXEL
    try:
        have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return
    if need > 0.75 * have:
        largest = int(math.sqrt(0.75 * have / BYTES_PER_PIXEL))
        raise ValueError(f"the float64 reference needs about {need / 2 ** 30:.0f} GiB for {size} x {size} pixels "
                         f"(this machine has {have / 2 ** 30:.0f} GiB): use a --size of {largest} or less")


class ReferenceRenderer:
    """``render(...)`` has the signature and output of ``GLRenderer.render``, in float64."""

    def __init__(self):
        self.warnings: list[str] = []
        self._samplers: dict = {}
        self._refl_envs: dict = {}  # (reflmaps.reflection_of's cache)
        self.env_samples = env64.SAMPLES  # Monte-Carlo samples per pixel and lobe of environment light

    def _sampler(self, key, slot, textures):
        if slot is None:
            return None
        wraps = slot.wraps if hasattr(slot, "wraps") else slot.clamp
        ck = (slot.path, slot.srgb, wraps)
        s = self._samplers.get(ck)
        if s is None:
            image, warning = (textures.load(slot) if textures is not None and slot.path else
                              (None, None) if not slot.path else (None, "no texture loader"))
            if warning and warning not in self.warnings:
                self.warnings.append(warning)
            if image is None:
                image = missing(slot)
            s = self._samplers[ck] = (_Sampler(image, slot.srgb and not image.is_float, wraps), image.channels)
        return s

    def render(self, mat, scene, mesh, settings, textures=None, **_ignored) -> np.ndarray:
        self.warnings = []
        self._samplers = {}
        k = max(1, math.ceil(math.sqrt(max(1, int(settings.msaa))))) if settings.msaa > 1 else 1
        check_memory(settings.size * k)
        big = self._render(mat, scene, mesh, settings, textures, settings.size * k)
        if k > 1:
            big = big.reshape(settings.size, k, settings.size, k, 4).mean(axis=(1, 3))
        return big

    def _render(self, mat, scene, mesh, settings, textures, size):
        from mtlstudio.preview.features import scene_features

        surface = isinstance(mat, SurfaceInputs)
        feats = surface_features(mat, scene.lights, settings, scene.environment) if surface else \
            scene_features(mat, scene.lights, scene.ambient, settings, environment=scene.environment,
                           ambient_env=scene.ambient_env)
        if settings.shading == "flat":
            mesh = mesh.flat()
        cam = scene.camera
        model = scale_matrix(*settings.scale)
        nmat = normal_matrix(model)
        vp = cam.view_proj()
        P = mesh.positions @ model[:3, :3].T + model[:3, 3]
        Nv = mesh.normals @ nmat.T
        tangents = mesh.tangent_frames()
        Tv = tangents[:, :3] @ model[:3, :3].T
        clip = np.hstack([P, np.ones((len(P), 1))]) @ vp.T
        w = clip[:, 3]
        front_ok = w > 1e-9
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = clip[:, :3] / w[:, None]
        win = (ndc[:, :2] + 1.0) * 0.5 * size
        depth = ndc[:, 2]
        tris = mesh.indices
        keep = front_ok[tris].all(axis=1)
        v = win[tris]
        area = (v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1]) - (v[:, 1, 1] - v[:, 0, 1]) * (
            v[:, 2, 0] - v[:, 0, 0])
        facing = area > 0  # counter-clockwise on screen: front-facing (GL's default)
        if mesh.single_sided:  # (a USD mesh without doubleSided: its back faces culled, as the GPU does)
            keep &= facing

        gouraud = None
        eye = np.asarray(cam.position, np.float64)
        if settings.shading == "gouraud" and not surface and mat.lighting > 0:
            Nn = lg.safe_normalize(Nv)
            Vn = lg.safe_normalize(eye - P)
            gouraud = lg.accumulate_lights(P, Nn, Vn, mat.Ns, scene.lights, specular="HAS_SPECULAR" in feats,
                                           model=settings.model, energy=settings.energy_normalized)

        ctx = dict(mat=mat, scene=scene, feats=feats, textures=textures, settings=settings, P=P, Nv=Nv, Tv=Tv,
                   uv=mesh.uvs, tan_w=tangents[:, 3], invw=1.0 / np.where(front_ok, w, 1.0), tris=tris,
                   gouraud=gouraud, vp=vp, size=size, win=win)
        out = background(scene, settings, size, vp)
        if "HAS_ALPHA" in feats:
            layers = [keep & ~facing, keep & facing]  # back faces, then front faces over them
        else:
            layers = [keep]
        for layer in layers:
            pix, tri, bary = _rasterize(win, depth, tris, size, layer)
            if len(pix) == 0:
                continue
            rgba = self._shade(ctx, pix, tri, bary, facing[tri])
            a = rgba[:, 3:4]
            out[pix] = rgba + (1.0 - a) * out[pix]
        return out.reshape(size, size, 4)[::-1].copy()

    def _interp(self, ctx, attr, tri, bary):
        """Perspective-correct interpolation of a per-vertex attribute."""
        t = ctx["tris"][tri]
        iw = ctx["invw"][t] * bary
        iw = iw / iw.sum(axis=1, keepdims=True)
        a = attr[t]
        return np.einsum("pk,pk...->p...", iw, a)

    def _bary_at(self, ctx, tri, pix, dx, dy):
        """Barycentrics of each pixel's triangle at the pixel centre shifted by (dx, dy)."""
        size = ctx["size"]
        cx = (pix % size) + 0.5 + dx
        cy = (pix // size) + 0.5 + dy
        v = ctx["win"][ctx["tris"][tri]]
        a, b, c = v[:, 0], v[:, 1], v[:, 2]
        area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        w0 = ((b[:, 0] - cx) * (c[:, 1] - cy) - (b[:, 1] - cy) * (c[:, 0] - cx)) / area
        w1 = ((c[:, 0] - cx) * (a[:, 1] - cy) - (c[:, 1] - cy) * (a[:, 0] - cx)) / area
        return np.stack([w0, w1, 1.0 - w0 - w1], axis=1)

    def _map(self, ctx, feature, uv):
        """The texels the map of ``feature`` (``HAS_MAP_KD``...) gives at ``uv``: the table says
        which statement that is (``features.feature_maps``), as it says the GPU's sampler."""
        mat = ctx["mat"]
        key = feature_maps()[feature]
        slot = mat.maps.get(key)
        s = self._sampler(key, slot, ctx["textures"])
        sampler, channels = s
        uvx = uv * np.asarray(slot.scale) + np.asarray(slot.offset)
        return sampler(uvx), slot, channels

    def _surface_input(self, ctx, key, uv, n):
        """A UsdPreviewSurface input at each pixel: its value, or its texture (texel * scale + bias)."""
        surf = ctx["mat"]
        t = surf.textures.get(key)
        if t is None:
            v = np.asarray(surf.value(key), np.float64)
            return np.broadcast_to(v, (n,) + v.shape).copy()
        sampler, _ = self._sampler(key, t, ctx["textures"])
        texel = sampler(t.st_of(uv)) * np.asarray(t.scale) + \
            np.asarray(t.bias)
        return texel[:, :3] if key in COLOUR_INPUTS else texel @ np.asarray(t.channel_weights())

    def _shade_surface(self, ctx, pix, tri, bary, front):
        """usdsurface.frag in float64."""
        surf, feats, scene = ctx["mat"], ctx["feats"], ctx["scene"]
        n = len(pix)
        uv = self._interp(ctx, ctx["uv"], tri, bary)

        def value(key):
            return self._surface_input(ctx, key, uv, n)

        diffuse = value("diffuseColor")
        alpha = np.ones(n)
        if "HAS_ALPHA" in feats:
            alpha = value("opacity")
            if "HAS_THRESHOLD" in feats:
                keep = alpha >= surf.value("opacityThreshold")
                alpha = np.where(keep, 1.0, 0.0)  # (discarded: nothing drawn, over anything)
            alpha = np.clip(alpha, 0.0, 1.0)
        N = lg.safe_normalize(self._interp(ctx, ctx["Nv"], tri, bary))
        N = np.where(front[:, None], N, -N)
        if "TEX_NORMAL" in feats:
            N = self._tangent_normal(ctx, tri, bary, N, value("normal"))
        P = self._interp(ctx, ctx["P"], tri, bary)
        V = lg.safe_normalize(np.asarray(scene.camera.position, np.float64) - P)
        inputs = dict(diffuse=diffuse, specular=value("specularColor"), metallic=np.clip(value("metallic"), 0.0, 1.0),
                      roughness=value("roughness"), clearcoat=value("clearcoat"),
                      clearcoat_roughness=value("clearcoatRoughness"), ior=np.full(n, surf.value("ior")),
                      occlusion=np.clip(value("occlusion"), 0.0, 1.0),
                      specular_workflow=np.full(n, surf.value("useSpecularWorkflow") == 1))
        color = s64.shade(P, N, V, scene.lights, scene.ambient, emissive=value("emissiveColor"), **inputs)
        if "HAS_ENV" in feats:
            color = color + env64.usd_surface(N, V, scene.environment, samples=self.env_samples, **inputs)
        color = np.maximum(color, 0.0)
        return np.concatenate([color * alpha[:, None], alpha[:, None]], axis=1)

    def _shade(self, ctx, pix, tri, bary, front):
        if isinstance(ctx["mat"], SurfaceInputs):
            return self._shade_surface(ctx, pix, tri, bary, front)
        mat, feats, scene, settings = ctx["mat"], ctx["feats"], ctx["scene"], ctx["settings"]
        n = len(pix)
        uv = self._interp(ctx, ctx["uv"], tri, bary)
        Kd = np.broadcast_to(np.asarray(mat.Kd, np.float64), (n, 3)).copy()
        if "HAS_MAP_KD" in feats:
            Kd *= self._map(ctx, "HAS_MAP_KD", uv)[0][:, :3]
        alpha = np.ones(n)
        if "HAS_ALPHA" in feats:
            alpha = np.full(n, mat.opacity)
            if "HAS_MAP_D" in feats:
                t, slot, ch = self._map(ctx, "HAS_MAP_D", uv)
                alpha = alpha * (t @ np.asarray(slot.channel_weights(ch)))
            alpha = np.clip(alpha, 0.0, 1.0)
        if "UNLIT" in feats:
            color = Kd
        else:
            color = np.zeros((n, 3))
            if "HAS_EMISSIVE" in feats:
                Ke = np.broadcast_to(np.asarray(mat.Ke, np.float64), (n, 3)).copy()
                if "HAS_MAP_KE" in feats:
                    Ke *= self._map(ctx, "HAS_MAP_KE", uv)[0][:, :3]
                color += Ke
            if "HAS_AMBIENT" in feats:
                Ka = np.broadcast_to(np.asarray(mat.Ka, np.float64), (n, 3)).copy()
                if "HAS_MAP_KA" in feats:
                    Ka *= self._map(ctx, "HAS_MAP_KA", uv)[0][:, :3]
                if "AMBIENT_ENV" in feats:
                    N0 = self._normal(ctx, pix, tri, bary, front, self._interp(ctx, ctx["P"], tri, bary), uv)
                    color += Ka * env64.irradiance(scene.environment, N0)
                else:
                    color += Ka * np.asarray(scene.ambient, np.float64)
            if ctx["gouraud"] is not None:
                diffuse = self._interp(ctx, ctx["gouraud"][0], tri, bary)
                specular = self._interp(ctx, ctx["gouraud"][1], tri, bary)
            else:
                P = self._interp(ctx, ctx["P"], tri, bary)
                N = self._normal(ctx, pix, tri, bary, front, P, uv)
                V = lg.safe_normalize(np.asarray(scene.camera.position, np.float64) - P)
                Ns = np.full(n, mat.Ns)
                if "HAS_MAP_NS" in feats:
                    t, slot, ch = self._map(ctx, "HAS_MAP_NS", uv)
                    Ns = Ns * np.maximum(t @ np.asarray(slot.channel_weights(ch)), 0.0)
                diffuse, specular = lg.accumulate_lights(P, N, V, Ns, scene.lights,
                                                         specular="HAS_SPECULAR" in feats, model=settings.model,
                                                         energy=settings.energy_normalized)
            color += Kd * diffuse
            Ks = np.broadcast_to(np.asarray(mat.Ks, np.float64), (n, 3)).copy()
            if "HAS_MAP_KS" in feats:
                Ks *= self._map(ctx, "HAS_MAP_KS", uv)[0][:, :3]
            if "HAS_SPECULAR" in feats:
                color += Ks * specular
            if "HAS_REFLECTION" in feats:
                color += self._reflection(ctx, pix, tri, bary, front, uv, Ks)
        color = np.maximum(color, 0.0)
        return np.concatenate([color * alpha[:, None], alpha[:, None]], axis=1)

    def _reflection(self, ctx, pix, tri, bary, front, uv, Ks):
        """Ks' Ir(R): the material's refl maps (else the scene's environment) about the mirror
        direction, blurred as sharpness asks (the Monte-Carlo prefilter integral)."""
        from mtlstudio.preview.reflmaps import reflection_of, sharpness_roughness

        mat, scene = ctx["mat"], ctx["scene"]
        own, warnings = reflection_of(mat, ctx["textures"], self._refl_envs)
        self.warnings += [w for w in warnings if w not in self.warnings]
        env = own or scene.environment
        if env is None:
            return np.zeros_like(Ks)
        P = self._interp(ctx, ctx["P"], tri, bary)
        N = self._normal(ctx, pix, tri, bary, front, P, uv)
        V = lg.safe_normalize(np.asarray(scene.camera.position, np.float64) - P)
        Kr = Ks
        if "REFL_FRESNEL" in ctx["feats"]:
            m = np.clip(1.0 - lg.dot(N, V), 0.0, 1.0)[:, None]
            Kr = Ks + (1.0 - Ks) * m ** 5
        return Kr * env64.prefiltered(env, lg.reflect(-V, N), sharpness_roughness(mat.sharpness))

    def _tangent_normal(self, ctx, tri, bary, N, tn):
        """A tangent-space normal ``tn`` in the world, through the pixel's tangent frame (N kept
        where the result has no length)."""
        T0 = self._interp(ctx, ctx["Tv"], tri, bary)
        wsign = np.where(self._interp(ctx, ctx["tan_w"], tri, bary) < 0, -1.0, 1.0)
        T = lg.safe_normalize(T0 - N * lg.dot(N, T0)[:, None])
        B = np.cross(N, T) * wsign[:, None]
        n2 = lg.safe_normalize(T * tn[:, 0:1] + B * tn[:, 1:2] + N * tn[:, 2:3])
        return np.where((lg.dot(n2, n2) > 0)[:, None], n2, N)

    def _normal(self, ctx, pix, tri, bary, front, P, uv):
        feats = ctx["feats"]
        N = lg.safe_normalize(self._interp(ctx, ctx["Nv"], tri, bary))
        N = np.where(front[:, None], N, -N)
        if "HAS_NORM" in feats:
            t, slot, _ = self._map(ctx, "HAS_NORM", uv)
            tn = t[:, :3] * 2.0 - 1.0
            tn[:, :2] *= slot.bm
            N = self._tangent_normal(ctx, tri, bary, N, tn)
        elif "HAS_BUMP" in feats:
            slot = ctx["mat"].maps[feature_maps()["HAS_BUMP"]]

            def height(uvs):
                t, _, ch = self._map(ctx, "HAS_BUMP", uvs)
                return (t @ np.asarray(slot.channel_weights(ch))) * slot.bm * BUMP_SCALE

            # derivatives over the 2x2 pixel quad, like GPU dFdx / dFdy: differences between the
            # quad's columns (rows), evaluated on the pixel's own triangle
            size = ctx["size"]
            ox = -((pix % size) % 2).astype(np.float64)
            oy = -((pix // size) % 2).astype(np.float64)
            bx0 = self._bary_at(ctx, tri, pix, ox, 0.0)
            b10 = self._bary_at(ctx, tri, pix, ox + 1.0, 0.0)
            by0 = self._bary_at(ctx, tri, pix, 0.0, oy)
            b01 = self._bary_at(ctx, tri, pix, 0.0, oy + 1.0)
            dpdx = self._interp(ctx, ctx["P"], tri, b10) - self._interp(ctx, ctx["P"], tri, bx0)
            dpdy = self._interp(ctx, ctx["P"], tri, b01) - self._interp(ctx, ctx["P"], tri, by0)
            dhdx = height(self._interp(ctx, ctx["uv"], tri, b10)) - height(self._interp(ctx, ctx["uv"], tri, bx0))
            dhdy = height(self._interp(ctx, ctx["uv"], tri, b01)) - height(self._interp(ctx, ctx["uv"], tri, by0))
            r1 = np.cross(dpdy, N)
            r2 = np.cross(N, dpdx)
            det = lg.dot(dpdx, r1)
            grad = np.where(det < 0, -1.0, 1.0)[:, None] * (dhdx[:, None] * r1 + dhdy[:, None] * r2)
            nb = lg.safe_normalize(np.abs(det)[:, None] * N - grad)
            N = np.where((lg.dot(nb, nb) > 0)[:, None], nb, N)
        return N
