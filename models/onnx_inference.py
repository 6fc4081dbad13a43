"""The detector's trained networks as ONNX Runtime runs them: how the robot looks.

Training stays in torch (``handlebt.models.detector``, ``handlebt.models.refiner``); a trained network is
translated here, layer by layer, into an ONNX graph and run by ONNX Runtime on one CPU thread, which fuses each
convolution with its activation and runs them in a blocked layout: about half torch's time for these
small networks on one core. The same outputs to float rounding (``tests/test_detector.py`` checks it).
Wrap networks loaded for inference in ``CompiledHandleNet`` and ``CompiledRefiner`` (what
``handlebt.models.detector.load_detector`` does); both are called as the torch modules are and give torch
tensors, so ``handlebt.models.detector.detect`` takes either.

The graphs are built from the modules' own weights (no exporter): this knows the layers the two
networks use, and refuses any other.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np
import onnxruntime
import torch
from torch import nn

from handlebt.models.refiner import CROP, FEATURES

if TYPE_CHECKING:
    import onnx

    from handlebt.models.detector import HandleNet
    from handlebt.models.refiner import HandleRefiner

OPSET = 17  # ONNX operator set: Conv, Relu, Resize, Gemm as these graphs use them
IR_VERSION = 8  # read by every onnxruntime since 1.10
SIZES_KEPT = 4  # image sizes a CompiledHandleNet keeps a session for (the least recently used goes)


class _Graph:
    """An ONNX graph under construction: nodes, weights, a fresh name for each value."""

    def __init__(self):
        # imported here, not with the module: onnx takes most of a second to import (its ml_dtypes), and
        # only building a graph needs it
        from onnx import TensorProto, checker, helper, numpy_helper

        self.helper, self.numpy_helper, self.checker = helper, numpy_helper, checker
        self.float = TensorProto.FLOAT
        self.nodes: list[onnx.NodeProto] = []
        self.weights: list[onnx.TensorProto] = []
        self._count = 0

    def name(self, stem: str) -> str:
        self._count += 1
        return f"{stem}_{self._count}"

    def weight(self, stem: str, value: np.ndarray) -> str:
        name = self.name(stem)
        self.weights.append(self.numpy_helper.from_array(np.ascontiguousarray(value), name))
        return name

    def node(self, op: str, inputs: list[str], stem: str | None = None, **attributes) -> str:
        out = self.name(stem or op.lower())
        self.nodes.append(self.helper.make_node(op, inputs, [out], **attributes))
        return out

    def output(self, value: str, name: str) -> None:
        """Name ``value`` as one of the graph's outputs."""
        self.nodes.append(self.helper.make_node("Identity", [value], [name]))

    def layers(self, block: nn.Module, x: str) -> str:
        """``x`` through a sequence of convolutions, linear layers and ReLUs (or one of them)."""
        for layer in (block if isinstance(block, nn.Sequential) else [block]):
            if isinstance(layer, nn.Conv2d):
                x = self.conv(layer, x)
            elif isinstance(layer, nn.Linear):
                inputs = [x, self.weight("w", layer.weight.detach().numpy())]
                if layer.bias is not None:
                    inputs.append(self.weight("b", layer.bias.detach().numpy()))
                x = self.node("Gemm", inputs, "gemm", transB=1)
            elif isinstance(layer, nn.ReLU):
                x = self.node("Relu", [x])
            else:
                raise TypeError(f"no ONNX translation for {type(layer).__name__}")
        return x

    def conv(self, conv: nn.Conv2d, x: str) -> str:
        if conv.padding_mode != "zeros" or isinstance(conv.padding, str):
            raise TypeError("only explicitly zero-padded convolutions translate")
        inputs = [x, self.weight("w", conv.weight.detach().contiguous().numpy())]
        if conv.bias is not None:
            inputs.append(self.weight("b", conv.bias.detach().numpy()))
        return self.node("Conv", inputs, "conv", kernel_shape=list(conv.kernel_size), strides=list(conv.stride),
                         pads=[*conv.padding, *conv.padding], dilations=list(conv.dilation), group=conv.groups)

    def upsampled_to(self, coarse: str, like: str) -> str:
        """``coarse`` upsampled (nearest) to the height and width of ``like``, as torch's
        ``F.interpolate(mode="nearest")`` does: source pixel floor(destination × in / out)."""
        batch_channels = self.dimensions(coarse, 0, 2)
        height_width = self.dimensions(like, 2, 4)
        sizes = self.node("Concat", [batch_channels, height_width], axis=0)
        return self.node("Resize", [coarse, "", "", sizes], mode="nearest",
                         coordinate_transformation_mode="asymmetric", nearest_mode="floor")

    def dimensions(self, value: str, start: int, end: int) -> str:
        """The sizes of ``value``'s dimensions ``start`` to ``end`` (exclusive), as a 1-D int64 tensor."""
        return self.node("Slice", [self.node("Shape", [value]), self.weight("start", np.array([start], np.int64)),
                                   self.weight("end", np.array([end], np.int64))])

    def value(self, name: str, shape: list[str | int]) -> onnx.ValueInfoProto:
        """A float tensor's declaration, for the graph's inputs and outputs (a name for a size that varies)."""
        return self.helper.make_tensor_value_info(name, self.float, shape)

    def model(self, inputs: list[onnx.ValueInfoProto], outputs: list[onnx.ValueInfoProto],
              name: str) -> onnx.ModelProto:
        graph = self.helper.make_graph(self.nodes, name, inputs, outputs, self.weights)
        model = self.helper.make_model(graph, opset_imports=[self.helper.make_opsetid("", OPSET)],
                                       producer_name="handlebt")
        model.ir_version = IR_VERSION
        self.checker.check_model(model)
        return model


def dense_graph(net: HandleNet) -> onnx.ModelProto:
    """The ONNX graph of a ``handlebt.models.detector.HandleNet`` folded for inference: image (1×4×H×W, as
    ``handlebt.models.detector.frame_input`` lays it out) → its heads stacked (1×(classes+4)×H/4×W/4: class
    logits, log sizes, offsets)."""
    if not net.folded:
        raise ValueError("fold the network's batch normalisation first (HandleNet.fold_batch_norm)")
    g = _Graph()
    s4 = g.layers(net.down1, g.layers(net.stem, "image"))
    s8 = g.layers(net.down2, s4)
    s16 = g.layers(net.down3, s8)

    def decoder(block, coarse: str, skip: str) -> str:  # a handlebt.models.detector._FoldedUp
        merged = g.node("Add", [g.conv(block.skip, skip), g.upsampled_to(g.conv(block.coarse, coarse), skip)])
        return g.layers(block.rest, merged)

    g.output(g.conv(net.heads, decoder(net.up1, decoder(net.up2, s16, s8), s4)), "heads")
    return g.model([g.value("image", [1, net.stem[0].in_channels, "height", "width"])],  # type: ignore[list-item]
                   [g.value("heads", [1, net.classes + 4, "rows", "columns"])], "handle_net")


def refiner_graph(refiner: HandleRefiner) -> onnx.ModelProto:
    """The ONNX graph of a ``handlebt.models.refiner.HandleRefiner``: square and stretched crops (N×C×32×32) and
    features (N×F) → class logits (N×classes) and edge corrections (N×4)."""
    g = _Graph()

    def branch(module: nn.ModuleDict, crops: str) -> str:
        flat = g.node("Flatten", [g.layers(module["convolutions"], crops)], axis=1)
        return g.layers(module["head"], g.node("Concat", [flat, "features"], axis=1))

    g.output(branch(refiner.kind, "square"), "logits")
    g.output(branch(refiner.edges, "stretched"), "edges")
    crop = ["crops", refiner.kind["convolutions"][0].in_channels, CROP, CROP]  # type: ignore[index]
    return g.model([g.value("square", crop), g.value("stretched", crop),
                    g.value("features", ["crops", FEATURES])],
                   [g.value("logits", ["crops", refiner.classes]), g.value("edges", ["crops", 4])],
                   "handle_refiner")


def session(model: onnx.ModelProto) -> onnxruntime.InferenceSession:
    """An ONNX Runtime session for ``model`` on one CPU thread that sleeps between runs (a robot's
    perception shares its cores with control, and each of collect's workers looks on its own core)."""
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = onnxruntime.GraphOptimizationLevel.ORT_ENABLE_ALL
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    options.log_severity_level = 3  # errors only
    return onnxruntime.InferenceSession(model.SerializeToString(), options, providers=["CPUExecutionProvider"])


def with_image_size(model: onnx.ModelProto, height: int, width: int) -> onnx.ModelProto:
    """A ``dense_graph`` for images of one size only: ONNX Runtime then folds the decoder's shape
    computations away and keeps its upsampling in the blocked layout, ~8 % of the network's time. The same
    outputs."""
    sized = type(model)()
    sized.CopyFrom(model)
    dims = sized.graph.input[0].type.tensor_type.shape.dim
    dims[2].dim_value, dims[3].dim_value = height, width
    return sized


def _array(tensor: torch.Tensor) -> np.ndarray:
    return np.ascontiguousarray(tensor.detach().numpy(), dtype=np.float32)


class CompiledHandleNet:
    """A folded ``handlebt.models.detector.HandleNet`` on ONNX Runtime: called like the network (image 1×4×H×W
    → class logits, log sizes, offsets, as torch tensors). What ``handlebt.models.detector.load_detector`` gives.
    Each image size gets its own session (``with_image_size``), made when first seen: a camera gives one."""

    def __init__(self, net: HandleNet):
        self.classes, self.width = net.classes, net.width
        self._graph = dense_graph(net)
        self._session_for = functools.lru_cache(maxsize=SIZES_KEPT)(self._new_session)

    def _new_session(self, height: int, width: int) -> onnxruntime.InferenceSession:
        return session(with_image_size(self._graph, height, width))

    def __call__(self, image: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        height, width = image.shape[-2:]
        (heads,) = self._session_for(height, width).run(None, {"image": _array(image)})
        return torch.from_numpy(heads).split([self.classes, 2, 2], 1)


class CompiledRefiner:
    """A ``handlebt.models.refiner.HandleRefiner`` on ONNX Runtime: called like it (square crops, stretched
    crops, features → class logits, edge corrections, as torch tensors)."""

    def __init__(self, refiner: HandleRefiner):
        self.classes, self.width = refiner.classes, refiner.width
        self._session = session(refiner_graph(refiner))

    def __call__(self, square: torch.Tensor, stretched: torch.Tensor,
                 features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        logits, edges = self._session.run(None, {"square": _array(square), "stretched": _array(stretched),
                                                 "features": _array(features)})
        return torch.from_numpy(logits), torch.from_numpy(edges)
