"""Environment maps on the GPU: each prefiltered environment (``prefilter.py``) uploaded once per
GL context as a float lat-long texture whose mip level i is roughness level i, its irradiance map,
and the DFG table; bound to the units above the material maps for the programs that read them
(``shaders/environment.glsl``)."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from mtlstudio.preview.prefilter import DEFAULT_KNOBS, dfg_table, prefiltered

#: texture units (the material maps use 0..11)
REFL_UNIT, RADIANCE_UNIT, IRRADIANCE_UNIT, DFG_UNIT = 12, 13, 14, 15
KEEP = 4  # environments kept uploaded per context


class EnvironmentTextures:
    """The environment textures of one GL context."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._chains: OrderedDict = OrderedDict()  # (digest, knobs) -> (radiance, irradiance, levels)
        self._dfg: dict = {}  # lut size -> texture
        self._black = None
        self.refl_envs: dict = {}  # reflmaps.reflection_of's cache

    def _upload_chain(self, levels) -> object:
        import moderngl

        h, w = levels[0].shape[:2]
        tex = self.ctx.texture((w, h), 3, np.ascontiguousarray(levels[0], np.float32).tobytes(), dtype="f4")
        if len(levels) > 1:
            tex.build_mipmaps(0, len(levels) - 1)  # (allocates the levels, then each is written)
            for i, lv in enumerate(levels[1:], 1):
                tex.write(np.ascontiguousarray(lv, np.float32).tobytes(), level=i)
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        else:
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        tex.repeat_x, tex.repeat_y = True, False
        return tex

    def chain(self, env, knobs=None):
        """``(radiance texture, irradiance texture, number of levels)`` of an environment."""
        knobs = knobs or DEFAULT_KNOBS
        key = (env.digest, knobs)
        hit = self._chains.get(key)
        if hit is None:
            import moderngl

            pref = prefiltered(env, knobs)
            irr = self.ctx.texture(pref.irradiance.shape[1::-1], 3, pref.irradiance.tobytes(), dtype="f4")
            irr.filter = (moderngl.LINEAR, moderngl.LINEAR)
            irr.repeat_x, irr.repeat_y = True, False
            hit = (self._upload_chain(pref.levels), irr, len(pref.levels))
            while len(self._chains) >= KEEP:
                _, old = self._chains.popitem(last=False)
                old[0].release()
                old[1].release()
            self._chains[key] = hit
        else:
            self._chains.move_to_end(key)
        return hit

    def dfg(self, size: int):
        tex = self._dfg.get(size)
        if tex is None:
            import moderngl

            table = dfg_table(size)[..., :3]
            tex = self._dfg[size] = self.ctx.texture((size, size), 3, np.ascontiguousarray(table).tobytes(),
                                                     dtype="f4")
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = False
        return tex

    def black(self):
        if self._black is None:
            self._black = self.ctx.texture((1, 1), 3, np.zeros(3, np.float32).tobytes(), dtype="f4")
        return self._black

    def bind_scene(self, members, set_uniform, env, knobs=None) -> None:
        """The scene's environment for ``u_env_*`` (HAS_ENV, AMBIENT_ENV)."""
        if "u_env_radiance" not in members and "u_env_irradiance" not in members:
            return
        knobs = knobs or DEFAULT_KNOBS
        radiance, irradiance, n = self.chain(env, knobs)
        for name, tex, unit in (("u_env_radiance", radiance, RADIANCE_UNIT), ("u_env_irradiance", irradiance,
                                IRRADIANCE_UNIT), ("u_env_dfg", self.dfg(knobs.lut), DFG_UNIT)):
            if name in members:
                tex.use(unit)
                members[name].value = unit
        set_uniform(members, "u_env_rot", env.rotation().T)
        set_uniform(members, "u_env_intensity", env.intensity)
        set_uniform(members, "u_env_lod_max", float(n - 1))

    def bind_reflection(self, members, set_uniform, env, roughness: float, knobs=None) -> None:
        """What a Blinn-Phong reflection shows, for ``u_refl_*`` (HAS_REFLECTION): ``env`` (the
        material's refl maps or the scene's environment; None: black) at the level of ``roughness``."""
        if "u_refl_radiance" not in members:
            return
        if env is None:
            self.black().use(REFL_UNIT)
            lod, rot, intensity = 0.0, np.eye(3), 0.0
        else:
            radiance, _, n = self.chain(env, knobs or DEFAULT_KNOBS)
            radiance.use(REFL_UNIT)
            lod, rot, intensity = roughness * (n - 1), env.rotation().T, env.intensity
        members["u_refl_radiance"].value = REFL_UNIT
        set_uniform(members, "u_refl_rot", rot)
        set_uniform(members, "u_refl_intensity", intensity)
        set_uniform(members, "u_refl_lod", float(lod))

    def release(self) -> None:
        for radiance, irradiance, _ in self._chains.values():
            radiance.release()
            irradiance.release()
        self._chains.clear()
        for tex in self._dfg.values():
            tex.release()
        self._dfg.clear()
        if self._black is not None:
            self._black.release()
            self._black = None
