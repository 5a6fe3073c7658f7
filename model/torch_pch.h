// Precompiled header of the LibTorch model library: torch/torch.h costs ~20 s
// per translation unit on 2 cores, so it is parsed once per build.
#pragma once
#include <torch/torch.h>
