"""The textures of a material network: ``UsdUVTexture`` prims with their ``UsdTransform2d``, and
the maps baked into textures USD can read (a roughness texture of ``map_Ns``, a normal map of a
height ``bump``).  ``NetworkTextures`` is a part of ``network.Network``: it writes through the
network's ``prim`` / ``attr`` / ``connect`` and its author's resolver and staging."""

from __future__ import annotations

import os

from mtlstudio.mtl import statements as st
from mtlstudio.mtl.document import display_text
from mtlstudio.mtl.resolver import BESIDE
from mtlstudio.mtl.semantics import map_factor
from mtlstudio.usd.mapping import f32, roughness_from_ns

#: the fallback texel of a texture that multiplies a factor (its output is then the factor)
NEUTRAL_FALLBACK = (1.0, 1.0, 1.0, 1.0)


class NetworkTextures:
    """The texture writers of ``network.Network`` (which has the state they use)."""

    def texture(self, key, tmap, colorspace, channel, *, scale=None, bias=None, factor_key=None, file_path=None,
                prim=None, fallback=NEUTRAL_FALLBACK):
        """A UsdUVTexture for ``tmap`` (or an already baked ``file_path``); its output attribute, or None.
        ``fallback``: the texel a viewer reads when it cannot find the file (white by default: the
        output is then the scale, the factor statement, as the MTL means a missing map)."""
        Gf, T = self.Gf, self.T
        if tmap is None:
            return None
        if file_path is None:
            r = self.resolver.resolve(tmap.path)
            status = r.status if not r.found else "an empty file" if os.path.getsize(r.path) == 0 else None
            if status is not None:
                return self.not_connected(key, status)
            if r.status == BESIDE:
                self.warn(f"{key} '{display_text(tmap.path)}': not where the path says; the file of that name "
                          f"beside the MTL is used ({os.path.basename(r.path)})")
            file_path, baked = r.path, False
        else:
            baked = True
        if channel == "auto":  # (alpha when the image has it, else red: the file must be read)
            from mtlstudio.images import channel_count

            try:
                channel = "a" if channel_count(file_path) in (2, 4) else "r"
            except OSError as e:
                return self.not_connected(key, f"cannot read the texture ({display_text(str(e))})")
        if factor_key is not None:
            scale, replaced = map_factor(scale)
            if replaced:
                self.warn(f"{factor_key} is 0 0 0 next to {key}: texture scale 1")
                self.kept[factor_key + "_factor"] = "black"  # (USD -> MTL gives back the 0 0 0 written)
            elif factor_key not in self.values:
                self.kept[factor_key + "_factor"] = "absent"  # (and writes no factor the MTL did not have)
        try:
            asset = self.asset(file_path)  # (a copy, or a PNG made of it, where the output needs one)
        except OSError as e:
            return self.not_connected(key, display_text(str(e)))
        tex = self.prim(self.m, prim or st.BY_KEYWORD[key].usd.prim, "Shader")
        self.attr(tex, "info:id", T.Token, "UsdUVTexture", uniform=True)
        self.attr(tex, "inputs:file", T.Asset, asset)
        self.used.add(key)
        self.connected[key] = (asset, baked, channel)
        self.attr(tex, "inputs:sourceColorSpace", T.Token, colorspace)
        wrap = "clamp" if tmap.option("clamp") else "repeat"
        self.attr(tex, "inputs:wrapS", T.Token, wrap)
        self.attr(tex, "inputs:wrapT", T.Token, wrap)
        if scale is not None and tuple(scale) != (1.0, 1.0, 1.0):
            self.attr(tex, "inputs:scale", T.Float4, Gf.Vec4f(*scale, 1.0))
        if bias is not None and tuple(bias) != (0.0, 0.0, 0.0):
            self.attr(tex, "inputs:bias", T.Float4, Gf.Vec4f(*bias, 0.0))
        if fallback is not None:
            self.attr(tex, "inputs:fallback", T.Float4, Gf.Vec4f(*fallback))
        self.texture_coordinates(tex, tmap)
        if channel == "rgb":
            return self.attr(tex, "outputs:rgb", T.Float3)
        return self.attr(tex, f"outputs:{channel}", T.Float)

    def texture_coordinates(self, tex, tmap):
        """``st`` straight from the reader, or through a ``UsdTransform2d`` for ``-s`` / ``-o``."""
        Gf, T = self.Gf, self.T
        st_in = self.attr(tex, "inputs:st", T.Float2)
        s, o = [f32(x) for x in tmap.option("s")], [f32(x) for x in tmap.option("o")]
        if (s[0], s[1]) == (1.0, 1.0) and (o[0], o[1]) == (0.0, 0.0):
            self.connect(st_in, self.st_out)
            return
        xf = self.prim(self.m, tex.name + "Transform", "Shader")
        self.attr(xf, "info:id", T.Token, "UsdTransform2d", uniform=True)
        self.connect(self.attr(xf, "inputs:in", T.Float2), self.st_out)
        if (s[0], s[1]) != (1.0, 1.0):
            self.attr(xf, "inputs:scale", T.Float2, Gf.Vec2f(s[0], s[1]))
        if (o[0], o[1]) != (0.0, 0.0):
            self.attr(xf, "inputs:translation", T.Float2, Gf.Vec2f(o[0], o[1]))
        self.connect(st_in, self.attr(xf, "outputs:result", T.Float2))

    def baked_roughness(self, tmap, ns, ks):
        """map_Ns baked into a roughness texture (PNG next to the output) through the roughness formula."""
        if tmap is None:
            return None
        r = self.resolver.resolve(tmap.path)
        if not r.found:
            return self.texture("map_Ns", tmap, "raw", "r")  # reports the missing file
        from mtlstudio.usd import bake

        out = self.bake("map_Ns", tmap, "roughness", lambda target: bake.bake_roughness(
            r.path, target, ns, ks, self.roughness, tmap.options.get("imfchan")))
        rough = roughness_from_ns(ns, self.roughness, ks or (1.0, 1.0, 1.0)) if ns is not None else 0.5
        return None if out is None else self.texture("map_Ns", tmap, "raw", "r", file_path=out,
                                                     fallback=(rough, rough, rough, 1.0))

    def bake(self, key, tmap, what, write):
        """A texture baked next to the output (``OUTDIR/<stem>_<material>_<what>.png``): written by
        ``write(target)``; an existing one is replaced only with ``force``; a texture that cannot be
        read is a warning, and the map is kept in customData."""
        from mtlstudio.usd import bake

        target = bake.baked_name(self.out_name, self.mat.name, what)
        if os.path.exists(target) and not self.force:
            raise FileExistsError(17, f"{target} exists (a texture baked for another conversion; use --force "
                                      "to overwrite)")
        try:
            return write(target)
        except OSError as e:
            why = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            return self.not_connected(key, f"cannot read the texture ({display_text(why)})")
