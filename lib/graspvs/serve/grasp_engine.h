// The grasp networks' fast inference path: GraspNet's eval-mode forward (grasp_cnn's head, or
// grasp_fcn's cells), rebuilt once for this CPU.
//
// CompileGraspNet snapshots the model's weights (later changes to the model are not seen) and
// returns a function equivalent to model->forward(x) in eval mode (batch norm with its running
// statistics, no dropout), to ~1e-6 on O(1) outputs. How (serve/conv_chain.h):
//  - each batch norm is folded into the preceding convolution's weights and bias (in double);
//  - the four convolutions (ReLU fused) and the three max-pools run as oneDNN primitives with
//    prepacked weights, created once per input shape (serve/onednn.h; the libdnnl.so.2 that
//    LibTorch itself loads), activations channels-last / oneDNN-blocked, every buffer allocated
//    once; for stride-1 3x3 convolutions Winograd and direct are both built on the first call
//    with a new shape, timed, and the faster kept;
//  - the fully connected layers run as BLAS matrix-vector products (batch 1) or products;
//    grasp_fcn's 3x3 cell convolutions (cell_convs) join the chain and its 1x1 cell_out is one
//    product over the cells.
// With options.onednn off (or in a build without oneDNN, or if oneDNN has no plan for a shape:
// a warning) the convolutions run as LibTorch's prepacked mkldnn ops instead (what
// torch.jit.optimize_for_inference uses); same results, ~25% slower. DescribeGraspEngine says which.
//
// Calls on one compiled function are serialised (it owns its buffers); compile one per thread to
// run in parallel. Threads: LibTorch's intra-op count (at::set_num_threads), as oneDNN uses it.
#pragma once

#include <functional>
#include <string>

#include "graspvs/serve/engine_options.h"

namespace at {
class Tensor;
}  // namespace at

namespace graspvs {

class GraspNet;

using GraspEngineOptions = EngineOptions;

// x: [N, 3, S, S] float, best in channels-last memory (as InputTensor makes it); returns the
// network's [N, outputs] (grasp_cnn: 5 or 6; grasp_fcn: its cells' rectangles, then their scores).
std::function<at::Tensor(const at::Tensor&)> CompileGraspNet(GraspNet model,
                                                             const GraspEngineOptions& options = {});

// What a compiled function runs for n images of side `side` on this machine: its one chain's
// path, and in words, e.g. "oneDNN 2.6.3: conv1 brgconv:avx512_core + pool jit:avx512_core, ...
// (timed: winograd 0.61 ms, direct 0.55 ms, 2 threads)". For logs and tests; builds (and times)
// the plan, so it costs a forward or two.
EngineDescription DescribeGraspEngine(GraspNet model, const GraspEngineOptions& options, int n, int side);

}  // namespace graspvs
