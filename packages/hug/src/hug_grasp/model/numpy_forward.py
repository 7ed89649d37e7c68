"""The HUG model's sampling pass in NumPy (float32), from a checkpoint's weights: no torch.

The same network as ``hug_model.py`` in evaluation mode, for one view (no batch axis), every
config but the DINOv2 backbone's (``prediction/loading.numpy_runs``). Each function names the
torch module it computes; the shapes are those of the small config (d = 128, 4096 points):

    image (3, 224, 224) uint8 -> small encoder -> patches (C, 16, 16)
    points (4096, 3) - query -> PointNeXt -> level-2 centroids (256, 3), features (64, 256)
    tokens = MLP([features | patches sampled at the centroids]) + pos(Fourier(centroids))  (256, d)
    q = query_embed(Fourier(query)) + attn(q, tokens);  scene = fusion([q, tokens])       (257, d)
    (shape_points k > 0) scene[0] += MLP(max over the k points nearest the query of MLP(p - q)),
    or MLP(their per-axis percentiles / 2 cm) with shape_code "percentiles"
    x ~ N(0, I) (S, 99);  50 Euler steps  x <- x - v(x, t, scene) / 50,  t = 1 ... 1/50

Operators follow torch's: farthest-point sampling from index 0, the ball query's first k
indices within the radius, distances as torch.cdist computes them (|a|² + |b|² − 2 a·b), exact
GELU (an erf to 1.5e-7) in the encoders and tanh GELU in the flow's MLPs. A test runs this
and the torch model on the same inputs and noise (``tests/test_numpy_engine.py``).
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from hug_grasp.data.grasp_state import GROUPS
from hug_grasp.errors import InputError
from hug_grasp.model.config import SHAPE_PERCENTILE_SCALE_M, SHAPE_PERCENTILES, HugConfig, check_guidance

F32 = np.float32


class Weights:
    """A checkpoint's arrays by name; ``take`` records what the network read, so that weights
    of another config are an error, as ``load_state_dict`` makes them for torch."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays, self.read = arrays, set()

    def take(self, name: str) -> np.ndarray:
        if name not in self.arrays:
            raise KeyError(name)
        self.read.add(name)
        return self.arrays[name].astype(F32, copy=False)

    def unread(self) -> list[str]:
        return sorted(k for k in self.arrays if k not in self.read and not k.endswith("num_batches_tracked"))


# --- elementwise and normalisation ----------------------------------------------------------


def erf(x: np.ndarray) -> np.ndarray:
    """Abramowitz & Stegun 7.1.26 (absolute error ≤ 1.5e-7), in float64."""
    x = x.astype(np.float64)
    s, a = np.sign(x), np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))))
    return s * (1.0 - poly * np.exp(-a * a))


def gelu(x: np.ndarray) -> np.ndarray:
    """``nn.GELU()``: x Φ(x)."""
    return (0.5 * x * (1.0 + erf(x / math.sqrt(2.0)))).astype(F32)


def gelu_tanh(x: np.ndarray) -> np.ndarray:
    """``nn.GELU(approximate="tanh")``."""
    inner = F32(math.sqrt(2.0 / math.pi)) * (x + F32(0.044715) * (x * x * x))  # x * x * x: 70x x**3
    return F32(0.5) * x * (F32(1.0) + np.tanh(inner))


def silu(x: np.ndarray) -> np.ndarray:
    return (x / (1.0 + np.exp(-x))).astype(F32)


def layer_norm(x: np.ndarray, weight=None, bias=None, eps: float = 1e-5) -> np.ndarray:
    mean = x.mean(-1, keepdims=True)
    var = np.square(x - mean).mean(-1, keepdims=True)
    y = (x - mean) / np.sqrt(var + F32(eps))
    return y if weight is None else y * weight + bias


def softmax(x: np.ndarray) -> np.ndarray:
    e = np.exp(x - x.max(-1, keepdims=True))
    return e / e.sum(-1, keepdims=True)


def linear(w: Weights, name: str, x: np.ndarray) -> np.ndarray:
    """``nn.Linear`` ``name``: x Wᵀ + b."""
    return x @ w.take(f"{name}.weight").T + w.take(f"{name}.bias")


def attention(q: np.ndarray, k: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Scaled dot-product attention, (..., heads, n, e) queries on (..., heads, m, e) keys."""
    scores = q @ np.swapaxes(k, -1, -2) / F32(math.sqrt(q.shape[-1]))
    return softmax(scores) @ v


def split_heads(x: np.ndarray, heads: int) -> np.ndarray:  # (..., n, d) -> (..., heads, n, d / heads)
    return np.swapaxes(x.reshape(*x.shape[:-1], heads, -1), -2, -3)


def merge_heads(x: np.ndarray) -> np.ndarray:  # (..., heads, n, e) -> (..., n, heads * e)
    x = np.swapaxes(x, -2, -3)
    return x.reshape(*x.shape[:-2], -1)


def in_projection(w: Weights, name: str, x: np.ndarray, part: int) -> np.ndarray:
    """Part 0 (queries), 1 (keys) or 2 (values) of ``nn.MultiheadAttention`` ``name``'s packed
    input projection, applied to x (..., d)."""
    W, b = w.take(f"{name}.in_proj_weight"), w.take(f"{name}.in_proj_bias")
    d = W.shape[1]
    return x @ W[part * d : (part + 1) * d].T + b[part * d : (part + 1) * d]


def multihead_attention(w: Weights, name: str, heads: int, x: np.ndarray, context: np.ndarray) -> np.ndarray:
    """``nn.MultiheadAttention`` ``name``: x (..., n, d) attends to context (..., m, d)."""
    q, k, v = (split_heads(in_projection(w, name, z, i), heads) for i, z in enumerate((x, context, context)))
    return linear(w, f"{name}.out_proj", merge_heads(attention(q, k, v)))


# --- image: SmallImageEncoder ---------------------------------------------------------------


def conv3x3(x: np.ndarray, weight: np.ndarray, bias: np.ndarray, stride: int) -> np.ndarray:
    """``nn.Conv2d(k=3, padding=1)`` on (C, H, W) by im2col."""
    c, h, wd = x.shape
    padded = np.pad(x, ((0, 0), (1, 1), (1, 1)))
    ho, wo = (h - 1) // stride + 1, (wd - 1) // stride + 1
    cols = np.empty((c, 3, 3, ho, wo), F32)
    for i in range(3):
        for j in range(3):
            cols[:, i, j] = padded[:, i : i + stride * ho : stride, j : j + stride * wo : stride]
    out = weight.reshape(len(weight), -1) @ cols.reshape(c * 9, ho * wo) + bias[:, None]
    return out.reshape(-1, ho, wo)


def group_norm(
    x: np.ndarray, groups: int, weight: np.ndarray, bias: np.ndarray, eps: float = 1e-5
) -> np.ndarray:
    c = x.shape[0]
    g = x.reshape(groups, -1)
    mean, var = g.mean(1, keepdims=True), g.var(1, keepdims=True)
    y = ((g - mean) / np.sqrt(var + F32(eps))).reshape(x.shape)
    return y * weight.reshape(c, 1, 1) + bias.reshape(c, 1, 1)


def adaptive_avg_pool(x: np.ndarray, size: int) -> np.ndarray:
    """``adaptive_avg_pool2d``: cell i covers [floor(i H / size), ceil((i + 1) H / size))."""
    c, h, wd = x.shape
    rows = [(i * h // size, -(-(i + 1) * h // size)) for i in range(size)]
    cols = [(j * wd // size, -(-(j + 1) * wd // size)) for j in range(size)]
    out = np.empty((c, size, size), F32)
    for i, (r0, r1) in enumerate(rows):
        band = x[:, r0:r1].mean(1)
        for j, (c0, c1) in enumerate(cols):
            out[:, i, j] = band[:, c0:c1].mean(1)
    return out


def small_image_encoder(w: Weights, image: np.ndarray) -> np.ndarray:
    """``SmallImageEncoder``: (3, 224, 224) uint8 -> (C, 16, 16) patch features."""
    p = "scene.image"
    mean, std = w.take(f"{p}.normalise.mean"), w.take(f"{p}.normalise.std")
    x = (image.astype(F32) / F32(255.0) - mean) / std
    for k, stride in ((0, 2), (3, 2), (6, 1)):  # conv, GroupNorm(8), GELU per stage
        x = conv3x3(x, w.take(f"{p}.body.{k}.weight"), w.take(f"{p}.body.{k}.bias"), stride)
        x = gelu(group_norm(x, 8, w.take(f"{p}.body.{k + 1}.weight"), w.take(f"{p}.body.{k + 1}.bias")))
    x = adaptive_avg_pool(x, 16)
    W = w.take(f"{p}.project.weight")[:, :, 0, 0]
    return (W @ x.reshape(len(x), -1) + w.take(f"{p}.project.bias")[:, None]).reshape(len(W), 16, 16)


# --- points: PointNeXt -----------------------------------------------------------------------


def cdist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, 3), (m, 3) -> (n, m) distances as ``torch.cdist`` computes them: √(|a|² + |b|² − 2 a·b)."""
    d2 = np.square(a).sum(1)[:, None] + np.square(b).sum(1)[None] - F32(2.0) * (a @ b.T)
    return np.sqrt(np.maximum(d2, F32(0.0)))


def farthest_point_sample(xyz: np.ndarray, m: int) -> np.ndarray:
    idx = np.zeros(m, np.int64)
    dist = np.full(len(xyz), np.inf, F32)
    last = 0
    for k in range(1, m):
        dist = np.minimum(dist, np.square(xyz - xyz[last]).sum(-1))
        last = int(dist.argmax())
        idx[k] = last
    return idx


def ball_query(support: np.ndarray, centers: np.ndarray, radius: float, k: int) -> np.ndarray:
    """(M, k): the first k support indices within ``radius`` of each center, padded with the first."""
    n = len(support)
    order = np.broadcast_to(np.arange(n), (len(centers), n))
    ranked = np.where(np.square(cdist(centers, support)) < F32(radius * radius), order, n)
    kk = min(k, n)
    first = np.sort(np.partition(ranked, kk - 1, axis=1)[:, :kk] if kk < n else ranked, axis=1)
    first = np.where(first == n, first[:, :1], first)
    if kk < k:
        first = np.concatenate([first, np.repeat(first[:, :1], k - kk, 1)], 1)
    return first


def conv_bn(w: Weights, name: str, x: np.ndarray, act: bool = True) -> np.ndarray:
    """``ConvBN`` ``name`` (1x1 conv without bias, BatchNorm in eval, ReLU) on (C, ...) channels first."""
    W = w.take(f"{name}.0.weight")
    W = W.reshape(len(W), -1)
    shape = x.shape
    y = (W @ x.reshape(shape[0], -1)).reshape(len(W), *shape[1:])
    mean, var = w.take(f"{name}.1.running_mean"), w.take(f"{name}.1.running_var")
    scale = w.take(f"{name}.1.weight") / np.sqrt(var + F32(1e-5))
    extra = (1,) * (len(shape) - 1)
    y = (y - mean.reshape(-1, *extra)) * scale.reshape(-1, *extra) + w.take(f"{name}.1.bias").reshape(
        -1, *extra
    )
    return np.maximum(y, F32(0.0)) if act else y


def grouped_max(w: Weights, name: str, xyz, feats, centers, *, radius: float, k: int) -> np.ndarray:
    """``group`` ('dp_fj': offsets / radius, then features) -> ConvBN ``name`` -> max over the k."""
    idx = ball_query(xyz, centers, radius, k)
    dp = (xyz[idx] - centers[:, None]) / F32(radius)  # (M, k, 3)
    grouped = np.concatenate([dp, feats.T[idx]], -1).transpose(2, 0, 1)  # (3 + C, M, k)
    return conv_bn(w, name, grouped).max(-1)


def pointnext(w: Weights, cfg: HugConfig, xyz: np.ndarray, feats: np.ndarray) -> tuple[list, list]:
    """``PointNeXt``: xyz (N, 3), feats (in_channels, N) -> (points, features) of every level."""
    pc, p = cfg.pointnext, "scene.points"
    f = w.take(f"{p}.stem.weight")[:, :, 0] @ feats + w.take(f"{p}.stem.bias")[:, None]

    def inv_res(name: str, xyz, f, radius):  # InvResMLP
        local = grouped_max(w, f"{name}.local", xyz, f, xyz, radius=radius, k=pc.nsample)
        pw = conv_bn(w, f"{name}.pw.1", conv_bn(w, f"{name}.pw.0", local), act=False)
        return np.maximum(pw + f, F32(0.0))

    for b in range(pc.blocks[0] - 1):
        f = inv_res(f"{p}.stem_blocks.{b}", xyz, f, pc.radius)
    points, features = [xyz], [f]
    r = pc.radius
    for k in range(1, len(pc.blocks)):
        idx = farthest_point_sample(xyz, len(xyz) // pc.strides[k])
        centers = xyz[idx]
        f = grouped_max(w, f"{p}.down.{k - 1}.mlp", xyz, f, centers, radius=r, k=pc.nsample)
        xyz = centers
        for b in range(pc.blocks[k] - 1):
            f = inv_res(f"{p}.stages.{k - 1}.{b}", xyz, f, 2 * r)
        points.append(xyz)
        features.append(f)
        r *= 2
    for j, k in enumerate(range(len(features) - 1, pc.decode_to, -1)):  # FeaturePropagation, deepest first
        fine, coarse = points[k - 1], points[k]
        dist = cdist(fine, coarse)
        idx = np.argsort(dist, axis=1, kind="stable")[:, :3]
        d = np.take_along_axis(dist, idx, 1)
        weight = 1.0 / (d + F32(1e-8))
        weight = weight / weight.sum(-1, keepdims=True)
        interp = (features[k].T[idx] * weight[..., None]).sum(1).T
        up = f"{p}.up.{j}.mlp"
        features[k - 1] = conv_bn(
            w, f"{up}.1", conv_bn(w, f"{up}.0", np.concatenate([interp, features[k - 1]]))
        )
    return points, features


# --- scene encoder ---------------------------------------------------------------------------


def fourier(w: Weights, x: np.ndarray) -> np.ndarray:
    """``FourierFeatures``: [sin(2π x Bᵀ), cos(2π x Bᵀ)]."""
    proj = (F32(2 * math.pi) * x) @ w.take("scene.fourier.B").T
    return np.concatenate([np.sin(proj), np.cos(proj)], -1)


def paint(patches: np.ndarray, points: np.ndarray, K: np.ndarray, size: int = 224) -> np.ndarray:
    """``model/painting.paint``: (C, h, w) features bilinearly sampled at the points' projections
    (``grid_sample``, align_corners=False, zeros outside), zero behind the camera or off the image."""
    c, h, wd = patches.shape
    z = np.maximum(points[:, 2:], F32(1e-6))
    uv = (points[:, :2] / z) @ K[:2, :2].T + K[:2, 2]
    grid = F32(2.0) * (uv + F32(0.5)) / F32(size) - F32(1.0)
    ix = ((grid[:, 0] + 1) * wd - 1) / 2
    iy = ((grid[:, 1] + 1) * h - 1) / 2
    x0, y0 = np.floor(ix).astype(np.int64), np.floor(iy).astype(np.int64)
    out = np.zeros((len(points), c), F32)
    for dx in (0, 1):
        for dy in (0, 1):
            xs, ys = x0 + dx, y0 + dy
            weight = (1 - np.abs(ix - xs)) * (1 - np.abs(iy - ys))
            inside = (xs >= 0) & (xs < wd) & (ys >= 0) & (ys < h)
            out[inside] += patches[:, ys[inside], xs[inside]].T * weight[inside, None]
    visible = (points[:, 2] > 1e-6) & (np.abs(grid) <= 1).all(-1)
    return out * visible[:, None]


def scene_encoder(w: Weights, cfg: HugConfig, inputs: dict[str, np.ndarray]) -> np.ndarray:
    """``SceneEncoder``: one view's inputs (``data.samples.make_inputs``) -> (1 + T, fusion_dim)."""
    query, K = inputs["query"], inputs["K"]
    patches = small_image_encoder(w, inputs["image"]) if cfg.runs_image_encoder else None
    if cfg.use_points:
        rel = inputs["points"] - query
        colours = inputs["colours"] if cfg.point_colours else np.zeros_like(inputs["colours"])
        levels, feats = pointnext(w, cfg, rel, np.concatenate([rel, colours], -1).T)
        centroids = levels[cfg.token_level] + query
        tok = feats[cfg.token_level].T
        if patches is not None:  # painting projects camera-frame points (model frame: R^T c)
            R = inputs.get("R_model_camera")
            seen = centroids if R is None else centroids @ R
            tok = np.concatenate([tok, paint(patches, seen, K)], -1)
        hidden = gelu(linear(w, "scene.token_mlp.0", tok))
        tokens = linear(w, "scene.token_mlp.2", hidden) + linear(w, "scene.pos", fourier(w, centroids))
    elif cfg.use_image:  # "RGB only": the patch features are the tokens
        patches = cast(np.ndarray, patches)  # use_image: the image encoder ran
        tokens = linear(w, "scene.image_tokens", patches.reshape(len(patches), -1).T)
    code = local_shape_code(w, cfg, inputs["points"], query) if cfg.shape_points else None
    if not (cfg.use_points or cfg.use_image):  # "shape only": the code is the one token
        tokens = cast(np.ndarray, code)[None]  # shape only: shape_points > 0
    q = linear(w, "scene.query_embed.2", gelu(linear(w, "scene.query_embed.0", fourier(w, query[None]))))
    q = q + multihead_attention(w, "scene.query_attn", cfg.fusion_heads, q, tokens)
    x = np.concatenate([q, tokens])
    for i in range(cfg.fusion_layers):  # nn.TransformerEncoderLayer, norm_first, GELU
        p = f"scene.fusion.layers.{i}"
        h = layer_norm(x, w.take(f"{p}.norm1.weight"), w.take(f"{p}.norm1.bias"))
        x = x + multihead_attention(w, f"{p}.self_attn", cfg.fusion_heads, h, h)
        h = layer_norm(x, w.take(f"{p}.norm2.weight"), w.take(f"{p}.norm2.bias"))
        x = x + linear(w, f"{p}.linear2", gelu(linear(w, f"{p}.linear1", h)))
    if cfg.fusion_norm:
        x = layer_norm(x, w.take("scene.fusion.norm.weight"), w.take("scene.fusion.norm.bias"))
    if code is not None:
        x[0] += code
    return x.astype(F32)


def local_shape_code(w: Weights, cfg: HugConfig, points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """``LocalShapeCode``: the code of the ``cfg.shape_points`` points nearest the query,
    (fusion_dim,). The max over points and their percentiles ignore the points' order, so
    ``argpartition`` picks the same set as torch's ``topk`` (up to exact ties of distance);
    NumPy's default percentile interpolates linearly, as ``torch.quantile`` does."""
    k = cfg.shape_points
    rel = points - query
    local = rel[np.argpartition(np.square(rel).sum(-1), k - 1)[:k]]
    if cfg.shape_code == "percentiles":
        spread = np.percentile(local, SHAPE_PERCENTILES, axis=0).T.reshape(-1).astype(F32)
        code_in = spread / F32(SHAPE_PERCENTILE_SCALE_M)
    else:
        h = gelu(linear(w, "scene.shape.point_mlp.0", local))
        code_in = linear(w, "scene.shape.point_mlp.4", gelu(linear(w, "scene.shape.point_mlp.2", h))).max(0)
    return linear(w, "scene.shape.out.2", gelu(linear(w, "scene.shape.out.0", code_in)))


# --- flow transformer ------------------------------------------------------------------------


class NumpyHugModel:
    """``HugModel`` for sampling, in NumPy: ``sample(inputs, noise, steps)``."""

    def __init__(self, cfg: HugConfig, arrays: dict[str, np.ndarray], where: str = "weights") -> None:
        self.cfg, self.w, self.where = cfg, Weights(arrays), where
        self.checked = False  # the first sample checks that the weights are those of the config

    def sample(
        self, inputs: dict[str, np.ndarray], noise: np.ndarray, steps: int = 50, *, guidance: float = 1.0
    ) -> np.ndarray:
        """(S, 99) normalised states by Euler integration from ``noise`` (t = 1) to data, the
        scene encoded once and its cross-attention keys/values computed once; ``guidance`` as in
        ``HugModel.sample``."""
        check_guidance(guidance, self.cfg)
        try:
            scene = scene_encoder(self.w, self.cfg, inputs)
            cond, kvs = self._prepare(scene)
            null = self._prepare_null() if guidance != 1.0 else None
            x = noise.astype(F32)
            for k in range(steps):
                # A float32 on purpose, as torch's t (velocity's annotation says float).
                t = F32(1.0 - k / steps)
                v = self.velocity(x, t, cond, kvs)  # pyright: ignore[reportArgumentType]
                if null is not None:
                    v_null = self.velocity(x, t, *null)  # pyright: ignore[reportArgumentType]
                    v = v_null + F32(guidance) * (v - v_null)
                x = x - v / F32(steps)
        except KeyError as exc:
            raise InputError(
                f"{self.where}: weights do not match the config (missing {exc.args[0]})"
            ) from None
        if not self.checked:
            # The torch model builds the position projection even when no point tokens use it,
            # and the null scene whether or not this sampling guides with it.
            idle = set() if self.cfg.use_points else {"scene.pos.weight", "scene.pos.bias"}
            idle |= {"flow.null_cond", "flow.null_context"} if null is None else set()
            unread = [k for k in self.w.unread() if k not in idle]
            if unread:
                raise InputError(
                    f"{self.where}: weights do not match the config "
                    f"({len(unread)} unexpected, e.g. {unread[0]})"
                )
            self.checked = True
        return x

    def _prepare(self, scene: np.ndarray) -> tuple[np.ndarray, list]:
        """``FlowTransformer.prepare``: the query token's conditioning, each block's keys/values."""
        w = self.w
        context = linear(w, "flow.context", scene)
        cond = linear(w, "flow.cond.2", silu(linear(w, "flow.cond.0", scene[:1])))
        return cond, self._keys_values(context)

    def _prepare_null(self) -> tuple[np.ndarray, list]:
        """``FlowTransformer.prepare_null``: the null scene's conditioning and keys/values."""
        return self.w.take("flow.null_cond"), self._keys_values(self.w.take("flow.null_context")[0])

    def _keys_values(self, context: np.ndarray) -> list:
        """Each block's cross-attention keys and values of ``context`` (T, d)."""
        w, heads = self.w, self.cfg.flow_heads
        cross = [f"flow.blocks.{i}.cross.attn" for i in range(self.cfg.flow_blocks)]
        return [tuple(split_heads(in_projection(w, c, context, j), heads) for j in (1, 2)) for c in cross]

    def velocity(self, x: np.ndarray, t: float, cond: np.ndarray, kvs: list) -> np.ndarray:
        """``FlowTransformer.forward`` for S samples of one scene at flow time t: (S, 99)."""
        w, heads = self.w, self.cfg.flow_heads
        parts = np.split(x, np.cumsum(GROUPS)[:-1], -1)
        h = np.stack([linear(w, f"flow.embed.{g}", p) for g, p in enumerate(parts)], 1)
        h = h + w.take("flow.group_pos")  # (S, 3 group tokens, d)
        c = silu(timestep_embedding(w, t) + cond)  # (1, d): every sample shares scene and time
        for i, (k, v) in enumerate(kvs):  # DiTBlock
            p = f"flow.blocks.{i}"
            modulation = np.split(linear(w, f"{p}.adaLN_modulation.1", c), 6, -1)
            shift1, scale1, gate1, shift2, scale2, gate2 = (m[:, None] for m in modulation)
            hn = modulate(h, shift1, scale1)
            h = h + gate1 * multihead_attention(w, f"{p}.attn", heads, hn, hn)
            s, n, d = h.shape  # the S samples' queries attend to the scene as one sequence
            q = split_heads(in_projection(w, f"{p}.cross.attn", h.reshape(s * n, d), 0), heads)
            h = h + linear(w, f"{p}.cross.attn.out_proj", merge_heads(attention(q, k, v))).reshape(s, n, d)
            hn = modulate(h, shift2, scale2)
            h = h + gate2 * linear(w, f"{p}.mlp.2", gelu_tanh(linear(w, f"{p}.mlp.0", hn)))
        shift, scale = (m[:, None] for m in np.split(linear(w, "flow.final.adaLN_modulation.1", c), 2, -1))
        h = modulate(h, shift, scale)
        return np.concatenate([linear(w, f"flow.final.heads.{g}", h[:, g]) for g in range(len(GROUPS))], -1)


def modulate(x: np.ndarray, shift: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``dit.modulate`` of the LayerNorm (no affine, eps 1e-6) of x."""
    return layer_norm(x, eps=1e-6) * (1 + scale) + shift


def timestep_embedding(w: Weights, t: float) -> np.ndarray:
    """``TimestepEmbedder``: MLP([cos(1000 t f), sin(1000 t f)]), (1, d)."""
    args = F32(t * 1000.0) * w.take("flow.t_embed.freqs")
    features = np.concatenate([np.cos(args), np.sin(args)])[None]
    return linear(w, "flow.t_embed.mlp.2", silu(linear(w, "flow.t_embed.mlp.0", features)))
