// EngineT, update: deferred (docs/PERFORMANCE.md): the rank-1 updates of law (14) are
// kept pending, P at most. Since W_j(k) = W_j + sum_i delta_i x_i^T over the pending i,
// each forward reads the stored W_j once and adds sum_i delta_i (x_i . x); the P updates
// go into W_j in one rank-P pass, fused with the forward of the sample that finds P
// pending. Per sample W_j is read once instead of read and written once. The same
// mathematics as update: sequential, another rounding order; the numbers depend only on
// the sample sequence and the schedule (flush() at each epoch's end and phase change),
// never on predict(), weights() or save(), which leave the pending updates alone.
#include "column_kernels.hpp"
#include "engine_impl.hpp"

namespace colearn::collaborative {

template <class T>
void EngineT<T>::forward_deferred(Layer& L, const Vec& x, bool may_apply) {
  L.z.setZero();
  const bool apply = may_apply && L.deferred_count == rank_;
  const Index* cols = nullptr;  // every column (column_kernels.hpp)
  Index n = L.inputs;
  if (skip_zero_) {  // the columns where something happens
    Index* list = L.active_columns.data();
    n = 0;
    for (Index c = 0; c < L.inputs; ++c)
      if (x[c] != T(0) || (apply && L.deferred_nonzero[static_cast<std::size_t>(c)])) list[n++] = c;
    cols = list;
  }
  if (apply) {
    kernels_->rank_update_forward(L.W.data(), L.ld, cols, n, L.deferred_deltas.data(), rank_,
                                  L.deferred_inputs.data(), L.deferred_inputs.rows(), L.z.data(), x.data());
    L.deferred_count = 0;
    if (skip_zero_) std::fill(L.deferred_nonzero.begin(), L.deferred_nonzero.end(), 0);
    return;
  }
  kernels_->forward(L.W.data(), L.ld, cols, n, nullptr, nullptr, L.z.data(), x.data());
  if (L.deferred_count > 0) {
    pending_dots(cols, n, L.deferred_inputs.data(), L.deferred_inputs.rows(), L.deferred_count, x.data(),
                 L.deferred_dots.data());
    add_pending_products(L.deferred_deltas.data(), L.ld, L.deferred_count, L.deferred_dots.data(), L.z.data());
  }
}

template <class T>
void EngineT<T>::push_deferred(Layer& L, const Vec& x_in) {
  const Index i = L.deferred_count;
  L.deferred_deltas.col(i) = L.pending_delta;
  L.deferred_inputs.row(i) = x_in.transpose();
  if (skip_zero_)
    for (Index c = 0; c < L.inputs; ++c)
      if (x_in[c] != T(0)) L.deferred_nonzero[static_cast<std::size_t>(c)] = 1;
  ++L.deferred_count;
  if (!fuse_ && L.deferred_count == rank_) flush_deferred(L);
}

template <class T>
void EngineT<T>::flush_deferred(Layer& L) {
  if (L.deferred_count == 0) return;
  const Index* cols = nullptr;  // every column (column_kernels.hpp)
  Index n = L.inputs;
  if (skip_zero_) {
    Index* list = L.active_columns.data();
    n = 0;
    for (Index c = 0; c < L.inputs; ++c)
      if (L.deferred_nonzero[static_cast<std::size_t>(c)]) list[n++] = c;
    cols = list;
    std::fill(L.deferred_nonzero.begin(), L.deferred_nonzero.end(), 0);
  }
  kernels_->rank_update(L.W.data(), L.ld, cols, n, L.deferred_deltas.data(), L.deferred_count,
                        L.deferred_inputs.data(), L.deferred_inputs.rows(), nullptr, nullptr);
  L.deferred_count = 0;
}

template <class T>
typename EngineT<T>::Mat EngineT<T>::effective_weights(const Layer& L) const {
  Mat W = L.W;
  if (deferred_ && L.deferred_count > 0)  // the flush's own pass, on a copy: the same numbers
    kernels_->rank_update(W.data(), L.ld, nullptr, L.inputs, L.deferred_deltas.data(),
                          L.deferred_count, L.deferred_inputs.data(), L.deferred_inputs.rows(), nullptr, nullptr);
  return W;
}

#define COLEARN_ENGINE_DEFERRED_INSTANTIATE(T)                                       \
  template void EngineT<T>::forward_deferred(Layer&, const Vec&, bool);              \
  template void EngineT<T>::push_deferred(Layer&, const Vec&);                       \
  template void EngineT<T>::flush_deferred(Layer&);                                  \
  template typename EngineT<T>::Mat EngineT<T>::effective_weights(const Layer&) const;
COLEARN_ENGINE_DEFERRED_INSTANTIATE(float)
COLEARN_ENGINE_DEFERRED_INSTANTIATE(double)
#undef COLEARN_ENGINE_DEFERRED_INSTANTIATE

}  // namespace colearn::collaborative
