// The VS models' fast inference path: a VsNetImpl's eval-mode forward(desired, current), rebuilt
// once for this CPU from the pieces of serve/conv_chain.h (folded batch norm, oneDNN primitives
// with prepacked weights and buffers made once per input shape, BLAS matrix-vector heads; the
// same LibTorch fallback as the grasp path, grasp_engine.h).
//
// CompileVsNet snapshots the weights (later changes to the model are not seen) and returns a
// function equal to model->forward(desired, current) in eval mode to ~1e-5 relative. Per model:
//  - vs1, vs2: the pair interleaved into one 6-channel channels-last map (what torch.cat does),
//    then one chain; Model 2's two conv4s run as one convolution with 256 filters whose output
//    halves are the two decoders' features, then the two heads;
//  - vs3: each encoder writes its 96 channels straight into its half of one 192-channel map (the
//    concatenation costs nothing), then conv4 + pool and the head;
//  - vs4: the two encoders, the correlation on their channels-last maps (vectorised loops), then
//    conv4 + pool and the head.
// Calls are serialised (the plans own their buffers); compile one per thread to run in parallel.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "graspvs/serve/engine_options.h"

namespace at {
class Tensor;
}  // namespace at

namespace graspvs {

class VsNetImpl;

// desired, current: [N, 3, H, W] float (best channels-last, as InputTensor makes them) -> [N, 6].
std::function<at::Tensor(const at::Tensor&, const at::Tensor&)> CompileVsNet(std::shared_ptr<VsNetImpl> model,
                                                                             const EngineOptions& options = {});

// What a compiled function runs for n pairs of width x height images, stage by stage: the path
// of each convolution chain (the encoder or both encoders, then the decoders' conv4 when the
// model has one) and in words. Builds (and times) the plans. For logs and tests.
EngineDescription DescribeVsEngine(std::shared_ptr<VsNetImpl> model, const EngineOptions& options, int n,
                                   int width, int height);

}  // namespace graspvs
