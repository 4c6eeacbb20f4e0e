"""graspvs's networks in PyTorch, layer for layer as lib/graspvs/models/ builds them in LibTorch.

Submodule names are the C++ ones (trunk.h, grasp_net.h, vs_nets.h), so a state dict written by
`graspvs export --format weights` (LibTorch's named_parameters() + named_buffers()) loads with
load_state_dict(..., strict=True) unchanged:

  GraspNet   trunk.{conv1,bn1,conv2,bn2,conv3,bn3,conv4}, head.{fc1,drop,fc2,out}
  GraspFcn   trunk.* (the same), cell_conv, cell_conv2.. (model.head_layers > 1), cell_out
  Vs1        trunk.* (6 channels in, a pool after conv3 too), head.*
  Vs2        encoder.{conv1..bn3}, linear.{conv4,head.*}, angular.{conv4,head.*}
  Vs3        encoder_desired.*, encoder_current.*, decoder.{conv4,head.*}
  Vs4        as Vs3, plus correlation (no parameters)

Every module is TorchScript-able (torch.jit.script). Inputs are NCHW float32, RGB, value / 127.5 - 1
(grasp.image_to_input).
"""
from typing import Any, List, Mapping

import torch
import torch.nn as nn
import torch.nn.functional as F

try:
    from typing import Final
except ImportError:  # Python < 3.8
    from torch.jit import Final  # type: ignore

VS_MODELS = ("vs1", "vs2", "vs3", "vs4")
GRASP_MODELS = ("grasp_cnn", "grasp_fcn")


def trunk_output_side(s: int, pool_after_conv3: bool, conv4: bool = True, last_pool: bool = True) -> int:
    """models/options.cc TrunkOutputSide: the trunk's output side for an input side s."""

    def conv(s: int, k: int, stride: int, pad: int) -> int:
        return (s + 2 * pad - k) // stride + 1

    s = conv(s, 3, 2, 1) // 2
    s = conv(s, 3, 2, 1) // 2
    s = conv(s, 3, 1, 1)
    if pool_after_conv3:
        s //= 2
    if not conv4:
        return s
    s = conv(s, 3, 1, 0)
    return s // 2 if last_pool else s


def _bn(c: int) -> nn.BatchNorm2d:
    # LibTorch's BatchNorm2d defaults (eps 1e-5, momentum 0.1, affine, running statistics).
    return nn.BatchNorm2d(c, eps=1e-5, momentum=0.1)


class ConvTrunk(nn.Module):
    """trunk.h ConvTrunk: conv 32 (3x3 s2 p1) + BN + pool; conv 164 (3x3 s2 p1) + BN + pool;
    conv 96 (3x3 p1) + BN [+ pool]; [conv 128 (3x3, no pad) [+ pool]]. ReLU after each conv."""

    pool_after_conv3: Final[bool]
    last_pool: Final[bool]

    def __init__(self, in_channels: int = 3, pool_after_conv3: bool = False, conv4: bool = True,
                 last_pool: bool = True):
        super().__init__()
        self.pool_after_conv3 = pool_after_conv3
        self.last_pool = last_pool
        self.conv1 = nn.Conv2d(in_channels, 32, 3, stride=2, padding=1)
        self.bn1 = _bn(32)
        self.conv2 = nn.Conv2d(32, 164, 3, stride=2, padding=1)
        self.bn2 = _bn(164)
        self.conv3 = nn.Conv2d(164, 96, 3, padding=1)
        self.bn3 = _bn(96)
        self.conv4 = nn.Conv2d(96, 128, 3) if conv4 else None

    def output_side(self, s: int) -> int:
        return trunk_output_side(s, self.pool_after_conv3, self.conv4 is not None, self.last_pool)

    def output_channels(self) -> int:
        return 128 if self.conv4 is not None else 96

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.max_pool2d(F.relu(self.bn1(self.conv1(x))), 2)
        x = F.max_pool2d(F.relu(self.bn2(self.conv2(x))), 2)
        x = F.relu(self.bn3(self.conv3(x)))
        if self.pool_after_conv3:
            x = F.max_pool2d(x, 2)
        if self.conv4 is None:
            return x
        x = F.relu(self.conv4(x))
        return F.max_pool2d(x, 2) if self.last_pool else x


class RegressionHead(nn.Module):
    """trunk.h RegressionHead: FC 256 + ReLU + dropout; FC 256 + ReLU; linear outputs."""

    def __init__(self, inputs: int, outputs: int, dropout: float = 0.5):
        super().__init__()
        self.fc1 = nn.Linear(inputs, 256)
        self.drop = nn.Dropout(dropout)
        self.fc2 = nn.Linear(256, 256)
        self.out = nn.Linear(256, outputs)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.drop(F.relu(self.fc1(x)))
        return self.out(F.relu(self.fc2(x)))


def grasp_rect_dims(angle: str) -> int:
    """GraspTargetCodec::Dims: the values of one rectangle (5 for theta, 6 for sincos)."""
    return 6 if angle == "sincos" else 5


def grasp_outputs(angle: str, hypotheses: int = 1) -> int:
    """GraspTargetCodec::Outputs: the rectangle, or K rectangles then K scores."""
    d = grasp_rect_dims(angle)
    return d if hypotheses == 1 else hypotheses * (d + 1)


class GraspNet(nn.Module):
    """grasp_net.h: the paper's grasp CNN. [B, 3, S, S] -> [B, 5] (theta) or [B, 6] (sincos); with
    hypotheses K > 1, [B, K * (D + 1)]: K rectangles, then K scores (grasp_codec.h)."""

    def __init__(self, input_size: int = 224, dropout: float = 0.5, angle: str = "theta", hypotheses: int = 1):
        super().__init__()
        if angle not in ("theta", "sincos"):
            raise ValueError("angle must be theta or sincos, got %r" % (angle,))
        if not 1 <= hypotheses <= 16:
            raise ValueError("model.hypotheses must be in [1, 16]")
        self.trunk = ConvTrunk(3, False, True)
        s = self.trunk.output_side(input_size)  # 224 -> 6
        if s < 1:
            raise ValueError("input_size %d leaves no features (it must be >= 64)" % input_size)
        self.head = RegressionHead(128 * s * s, grasp_outputs(angle, hypotheses), dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(torch.flatten(self.trunk(x), 1))


class GraspFcn(nn.Module):
    """grasp_net.h grasp_fcn: the same trunk, then conv 3x3 128 + ReLU and a 1x1 conv to A (D + 1)
    values per cell of its G x G grid (hypotheses = G * G: 36 at 224, or 144 on conv4's map before
    the last pool). [B, 3, S, S] -> [B, K * (D + 1)], K = G * G * A: the K rectangles (a cell's
    centre is its offset from the cell's middle, in cells), then the K scores; rectangle k = cell *
    A + anchor, cells row-major (GraspNetImpl::CellsForward)."""

    grid: Final[int]
    anchors: Final[int]
    dims: Final[int]

    def __init__(self, input_size: int = 224, angle: str = "theta", hypotheses: int = 36, angle_anchors: int = 1,
                 head_channels: int = 128, head_layers: int = 1):
        super().__init__()
        if angle not in ("theta", "sincos"):
            raise ValueError("angle must be theta or sincos, got %r" % (angle,))
        g, fine = trunk_output_side(input_size, False), trunk_output_side(input_size, False, True, False)
        if g < 2:
            raise ValueError("input_size %d leaves fewer than 2 x 2 cells (it must be >= 96)" % input_size)
        if hypotheses not in (g * g, fine * fine):
            raise ValueError("model.hypotheses must be %d or %d for grasp_fcn at %d, got %d" % (
                g * g, fine * fine, input_size, hypotheses))
        if not 1 <= angle_anchors <= 8:
            raise ValueError("model.angle_anchors must be in [1, 8]")
        if not 8 <= head_channels <= 1024:
            raise ValueError("model.head_channels must be in [8, 1024]")
        if not 1 <= head_layers <= 4:
            raise ValueError("model.head_layers must be in [1, 4]")
        last_pool = hypotheses == g * g
        self.grid = g if last_pool else fine
        self.anchors = angle_anchors
        self.dims = grasp_rect_dims(angle)
        self.trunk = ConvTrunk(3, False, True, last_pool)
        # the head's 3x3 convolutions: cell_conv, cell_conv2, ... (GraspNetImpl::cell_convs)
        self.cell_conv = nn.Conv2d(128, head_channels, 3, padding=1)
        for i in range(2, head_layers + 1):
            setattr(self, "cell_conv%d" % i, nn.Conv2d(head_channels, head_channels, 3, padding=1))
        self.cell_out = nn.Conv2d(head_channels, angle_anchors * (self.dims + 1), 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.relu(self.cell_conv(self.trunk(x)))
        # hasattr is decided when TorchScript compiles, so it compiles only the layers this head has
        if hasattr(self, "cell_conv2"):
            x = F.relu(self.cell_conv2(x))
        if hasattr(self, "cell_conv3"):
            x = F.relu(self.cell_conv3(x))
        if hasattr(self, "cell_conv4"):
            x = F.relu(self.cell_conv4(x))
        conv = self.cell_out(x)
        b, g, a, d = conv.size(0), self.grid, self.anchors, self.dims
        f = conv.view(b, a, d + 1, g, g)
        step = 2.0 / g
        middle = (torch.arange(g, dtype=f.dtype, device=f.device) + 0.5) * step - 1
        cx = middle.view(1, 1, 1, g) + f[:, :, 0] * step
        cy = middle.view(1, 1, g, 1) + f[:, :, 1] * step
        rects = torch.cat([cx.unsqueeze(2), cy.unsqueeze(2), f[:, :, 2:d]], 2)
        return torch.cat([rects.permute(0, 3, 4, 1, 2).reshape(b, g * g * a * d),
                          f[:, :, d].permute(0, 2, 3, 1).reshape(b, g * g * a)], 1)


def _encoder(in_channels: int) -> ConvTrunk:
    """vs_nets.cc Encoder: conv1..conv3 with the pool after conv3, 96 channels out."""
    return ConvTrunk(in_channels, True, False)


def _encoder_side(s: int) -> int:
    return trunk_output_side(s, True, False)


class VsDecoder(nn.Module):
    """vs_nets.h VsDecoder: conv4 128 (3x3, no pad) + ReLU + 2x2 max-pool, then the head."""

    def __init__(self, in_channels: int, side_w: int, side_h: int, outputs: int, dropout: float = 0.5):
        super().__init__()
        self.conv4 = nn.Conv2d(in_channels, 128, 3)
        flatten = 128 * ((side_w - 2) // 2) * ((side_h - 2) // 2)
        if flatten <= 0:
            raise ValueError("VsDecoder: a %dx%d map leaves no features after conv4 and its pool" % (side_w, side_h))
        self.head = RegressionHead(flatten, outputs, dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.max_pool2d(F.relu(self.conv4(x)), 2)
        return self.head(torch.flatten(x, 1))


class Correlation(nn.Module):
    """correlation.h: channel k at (x, y) is the mean over channels of f1(x, y) * f2(x + dx, y + dy),
    displacements -max..max in steps of `stride`, dy-major; f2 is zero outside its map."""

    max_displacement: Final[int]
    stride: Final[int]

    def __init__(self, max_displacement: int = 4, stride: int = 2):
        super().__init__()
        if not (stride >= 1 and max_displacement >= 0 and max_displacement % stride == 0):
            raise ValueError("Correlation: max_displacement (%d) must be a non-negative multiple of stride (%d)"
                             % (max_displacement, stride))
        self.max_displacement = max_displacement
        self.stride = stride

    def output_channels(self) -> int:
        n = 2 * (self.max_displacement // self.stride) + 1
        return n * n

    def forward(self, f1: torch.Tensor, f2: torch.Tensor) -> torch.Tensor:
        d = self.max_displacement
        h, w = f1.shape[2], f1.shape[3]
        f2p = F.pad(f2, [d, d, d, d])
        inv_c = 1.0 / float(f1.shape[1])
        out: List[torch.Tensor] = []
        for dy in range(-d, d + 1, self.stride):
            for dx in range(-d, d + 1, self.stride):
                shifted = f2p.narrow(2, d + dy, h).narrow(3, d + dx, w)
                out.append((f1 * shifted).sum(1) * inv_c)
        return torch.stack(out, 1)


def _check_vs(width: int, height: int, dropout: float, corr_max_displacement: int, corr_stride: int,
              fine_grid: bool = False) -> None:
    """options.cc VsNetOptions::Validate."""
    for key, s in (("width", width), ("height", height)):
        if s < 1 or trunk_output_side(s, not fine_grid, True) < 1:
            raise ValueError("model.%s %d leaves no features after conv4 and its pool" % (key, s))
    if not (0 <= dropout < 1):
        raise ValueError("model.dropout must be in [0, 1)")
    if corr_stride < 1 or corr_max_displacement < 0 or corr_max_displacement % corr_stride != 0:
        raise ValueError("model.corr_max_displacement must be a non-negative multiple of model.corr_stride")


class Vs1(nn.Module):
    """VS Model 1 (VsDirect): the pair concatenated (6 channels), the trunk with a pool after conv3
    (without it when fine_grid: model.fine_grid)."""

    def __init__(self, width: int = 640, height: int = 360, dropout: float = 0.5,
                 corr_max_displacement: int = 4, corr_stride: int = 2, fine_grid: bool = False):
        super().__init__()
        _check_vs(width, height, dropout, corr_max_displacement, corr_stride, fine_grid)
        self.trunk = ConvTrunk(6, not fine_grid, True)
        self.head = RegressionHead(128 * self.trunk.output_side(width) * self.trunk.output_side(height), 6, dropout)

    def forward(self, desired: torch.Tensor, current: torch.Tensor) -> torch.Tensor:
        return self.head(torch.flatten(self.trunk(torch.cat([desired, current], 1)), 1))


class Vs2(nn.Module):
    """VS Model 2 (VsSharedEncoder): one encoder on the pair, a "linear" and an "angular" decoder."""

    def __init__(self, width: int = 640, height: int = 360, dropout: float = 0.5,
                 corr_max_displacement: int = 4, corr_stride: int = 2):
        super().__init__()
        _check_vs(width, height, dropout, corr_max_displacement, corr_stride)
        w, h = _encoder_side(width), _encoder_side(height)
        self.encoder = _encoder(6)
        self.linear = VsDecoder(96, w, h, 3, dropout)
        self.angular = VsDecoder(96, w, h, 3, dropout)

    def forward(self, desired: torch.Tensor, current: torch.Tensor) -> torch.Tensor:
        f = self.encoder(torch.cat([desired, current], 1))
        return torch.cat([self.linear(f), self.angular(f)], 1)


class Vs3(nn.Module):
    """VS Model 3 (VsTwoEncoder): an encoder per image, features concatenated (desired first)."""

    def __init__(self, width: int = 640, height: int = 360, dropout: float = 0.5,
                 corr_max_displacement: int = 4, corr_stride: int = 2):
        super().__init__()
        _check_vs(width, height, dropout, corr_max_displacement, corr_stride)
        self.encoder_desired = _encoder(3)
        self.encoder_current = _encoder(3)
        self.decoder = VsDecoder(192, _encoder_side(width), _encoder_side(height), 6, dropout)

    def forward(self, desired: torch.Tensor, current: torch.Tensor) -> torch.Tensor:
        return self.decoder(torch.cat([self.encoder_desired(desired), self.encoder_current(current)], 1))


class Vs4(nn.Module):
    """VS Model 4 (VsCorrelation): two encoders, the correlation of their maps, one decoder."""

    def __init__(self, width: int = 640, height: int = 360, dropout: float = 0.5,
                 corr_max_displacement: int = 4, corr_stride: int = 2):
        super().__init__()
        _check_vs(width, height, dropout, corr_max_displacement, corr_stride)
        self.encoder_desired = _encoder(3)
        self.encoder_current = _encoder(3)
        self.correlation = Correlation(corr_max_displacement, corr_stride)
        self.decoder = VsDecoder(self.correlation.output_channels(), _encoder_side(width), _encoder_side(height), 6,
                                 dropout)

    def forward(self, desired: torch.Tensor, current: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.correlation(self.encoder_desired(desired), self.encoder_current(current)))


VS_CLASSES = {"vs1": Vs1, "vs2": Vs2, "vs3": Vs3, "vs4": Vs4}

_VS_KEYS = ("width", "height", "dropout", "corr_max_displacement", "corr_stride", "fine_grid")
_GRASP_KEYS = ("input_size", "dropout", "angle", "hypotheses", "angle_anchors", "head_channels", "head_layers")


def build_model(name: str, options: Mapping[str, Any] = None) -> nn.Module:
    """The network `name` (grasp_cnn, grasp_fcn, vs1..vs4) with `options` (the C++ defaults for
    missing keys; grasp_fcn's hypotheses: its 6 x 6 cells at 224)."""
    options = dict(options or {})
    if name == "grasp_fcn":
        kw = {k: options[k] for k in _GRASP_KEYS if k in options}
        s = int(kw.get("input_size", 224))
        return GraspFcn(s, str(kw.get("angle", "theta")), int(kw.get("hypotheses", trunk_output_side(s, False) ** 2)),
                        int(kw.get("angle_anchors", 1)), int(kw.get("head_channels", 128)), int(kw.get("head_layers", 1)))
    if name in GRASP_MODELS:
        kw = {k: options[k] for k in _GRASP_KEYS if k in options}
        if int(kw.get("angle_anchors", 1)) != 1:
            raise ValueError("model.angle_anchors needs grasp_fcn, not %s" % name)
        if int(kw.get("head_channels", 128)) != 128 or int(kw.get("head_layers", 1)) != 1:
            raise ValueError("model.head_channels and model.head_layers need grasp_fcn, not %s" % name)
        return GraspNet(int(kw.get("input_size", 224)), float(kw.get("dropout", 0.5)), str(kw.get("angle", "theta")),
                        int(kw.get("hypotheses", 1)))
    if name in VS_CLASSES:
        kw = {k: options[k] for k in _VS_KEYS if k in options}
        for k in ("width", "height", "corr_max_displacement", "corr_stride"):
            if k in kw:
                kw[k] = int(kw[k])
        if "dropout" in kw:
            kw["dropout"] = float(kw["dropout"])
        if bool(kw.pop("fine_grid", False)):  # Vs1's argument alone (its default: False)
            if name != "vs1":
                raise ValueError("model.fine_grid is for vs1 only, not %s" % name)
            kw["fine_grid"] = True
        return VS_CLASSES[name](**kw)
    raise ValueError("unknown model %r (expected one of %s)" % (name, ", ".join(GRASP_MODELS + VS_MODELS)))


def build(meta: Mapping[str, Any]) -> nn.Module:
    """The network a weights file's meta describes (meta["model"], meta["options"])."""
    return build_model(str(meta["model"]), meta.get("options") or {})


def count_trainable(model: nn.Module) -> int:
    """Trainable parameters (requires_grad), as grasp_net.h CountTrainable and `graspvs info`."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
