// The kernel library's public interface in one include: every op's entry
// points (kernels/<op>/<op>.hpp), the KernelContext they take first, their
// *ScratchBytes twins and the ISA choice. One folder per op holds its
// reference (<op>_ref.*), its entry points (<op>.*) and its SIMD variants
// (<op>_<types>_<isa>.cpp); docs/numerics.md describes the layout.
#pragma once

#include "kernels/context.hpp"
#include "kernels/conv2d/conv2d.hpp"
#include "kernels/conv2d/conv2d_max_pool.hpp"
#include "kernels/elementwise/add.hpp"
#include "kernels/elementwise/elementwise.hpp"
#include "kernels/fully_connected/fully_connected.hpp"
#include "kernels/layernorm/layernorm.hpp"
#include "kernels/matmul/matmul.hpp"
#include "kernels/parallel.hpp"
#include "kernels/pool/pool.hpp"
#include "kernels/softmax/softmax.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"
