#include "kernels/matmul/matmul_ref.hpp"

namespace sqhoi::ref {
namespace {

// Largest element index a [heads][rows][cols] slice touches, or -1 if invalid.
template <typename T>
int64_t LastIndex(const MatrixSlices<T>& s, int32_t heads, int32_t rows, int32_t cols) {
  if (s.row_stride < 0 || s.head_stride < 0) return -1;
  return int64_t{heads - 1} * s.head_stride + int64_t{rows - 1} * s.row_stride + (cols - 1);
}

template <typename T>
Status CheckSlices(const MatrixSlices<T>& s, int32_t heads, int32_t rows, int32_t cols, const char* message) {
  if (s.data == nullptr) return Status::Error(StatusCode::kInvalidArgument, message);
  if (s.row_stride < cols) return Status::Error(StatusCode::kInvalidArgument, message, cols, s.row_stride);
  const int64_t last = LastIndex(s, heads, rows, cols);
  if (last < 0 || last >= s.size) return Status::Error(StatusCode::kInvalidArgument, message, last + 1, s.size);
  return Status::Ok();
}

}  // namespace

template <typename TA, typename TC>
Status ValidateMatMul(bool b_transposed, const MatMulShape& sh, const MatMulQuant& q, const MatrixSlices<const TA>& a,
                      const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  if (sh.heads < 1 || sh.m < 1 || sh.n < 1 || sh.k < 1)
    return Status::Error(StatusCode::kInvalidArgument, "matmul: heads, m, n and k must be >= 1");
  SQHOI_RETURN_IF_ERROR(CheckSlices(a, sh.heads, sh.m, sh.k, "matmul: A slices (null, row stride < k, or beyond size)"));
  SQHOI_RETURN_IF_ERROR(b_transposed ? CheckSlices(b, sh.heads, sh.n, sh.k, "matmul: B slices [N][K] (null, row stride < k, or beyond size)")
                                     : CheckSlices(b, sh.heads, sh.k, sh.n, "matmul: B slices [K][N] (null, row stride < n, or beyond size)"));
  SQHOI_RETURN_IF_ERROR(CheckSlices(c, sh.heads, sh.m, sh.n, "matmul: C slices (null, row stride < n, or beyond size)"));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TA>(a.zero_point, "matmul: A zero point outside its type"));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<int8_t>(b.zero_point, "matmul: B zero point outside int8"));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TC>(c.zero_point, "matmul: C zero point outside its type"));
  SQHOI_RETURN_IF_ERROR(CheckActivation<TC>(q.activation, "matmul: activation range outside the output type"));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.output, "matmul: output requantizer out of range"));
  const int64_t bound = int64_t{sh.k} * MaxAbsOffset<TA>(a.zero_point) * MaxAbsOffset<int8_t>(b.zero_point);
  if (bound > kAccumulatorMax)
    return Status::Error(StatusCode::kUnsupported, "matmul: accumulator bound exceeds int32 (k too large)", kAccumulatorMax, bound);
  return Status::Ok();
}

namespace {

// b_transposed: B is [N][K] (A * B^T), else [K][N] (A * B).
template <typename TA, typename TC>
Status MatMul(bool b_transposed, const MatMulShape& sh, const MatMulQuant& q, const MatrixSlices<const TA>& a,
              const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  SQHOI_RETURN_IF_ERROR((ValidateMatMul<TA, TC>(b_transposed, sh, q, a, b, c)));
  for (int32_t h = 0; h < sh.heads; ++h) {
    const TA* ah = a.data + int64_t{h} * a.head_stride;
    const int8_t* bh = b.data + int64_t{h} * b.head_stride;
    TC* ch = c.data + int64_t{h} * c.head_stride;
    for (int32_t i = 0; i < sh.m; ++i) {
      const TA* arow = ah + int64_t{i} * a.row_stride;
      for (int32_t j = 0; j < sh.n; ++j) {
        int32_t acc = 0;
        for (int32_t t = 0; t < sh.k; ++t) {
          const int32_t bv = b_transposed ? bh[int64_t{j} * b.row_stride + t] : bh[int64_t{t} * b.row_stride + j];
          acc += (int32_t{arow[t]} - a.zero_point) * (bv - b.zero_point);
        }
        const int64_t y = int64_t{q.output.Apply(acc)} + c.zero_point;
        ch[int64_t{i} * c.row_stride + j] =
            static_cast<TC>(y < q.activation.min ? q.activation.min : (y > q.activation.max ? q.activation.max : y));
      }
    }
  }
  return Status::Ok();
}

}  // namespace

template <typename TA, typename TC>
Status MatMulABt(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                 const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMul<TA, TC>(true, shape, quant, a, b, c);
}

template <typename TA, typename TC>
Status MatMulAB(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMul<TA, TC>(false, shape, quant, a, b, c);
}

#define SQHOI_INSTANTIATE_MATMUL(TA, TC)                                                                 \
  template Status ValidateMatMul<TA, TC>(bool, const MatMulShape&, const MatMulQuant&,                    \
                                         const MatrixSlices<const TA>&, const MatrixSlices<const int8_t>&, \
                                         const MatrixSlices<TC>&);                                         \
  template Status MatMulABt<TA, TC>(const MatMulShape&, const MatMulQuant&, const MatrixSlices<const TA>&, \
                                    const MatrixSlices<const int8_t>&, const MatrixSlices<TC>&);           \
  template Status MatMulAB<TA, TC>(const MatMulShape&, const MatMulQuant&, const MatrixSlices<const TA>&,  \
                                   const MatrixSlices<const int8_t>&, const MatrixSlices<TC>&);
SQHOI_MATMUL_TYPES(SQHOI_INSTANTIATE_MATMUL)
#undef SQHOI_INSTANTIATE_MATMUL

}  // namespace sqhoi::ref
