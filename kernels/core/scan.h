// Exclusive prefix sum on the device: out[0] = 0, out[k+1] = out[k] + in[k], for k < n.
// Three passes (block sums, serial scan of the block sums, block-local scans), so it runs in
// parallel on a GPU without host round trips; out[n] is the total.
#pragma once
#include <cstdint>

#include "kernels/core/device_array.h"
#include "kernels/core/parallel.h"

namespace odem {

class ExclusiveScan {
 public:
  // in: n entries, out: n + 1 entries (device pointers). Returns nothing; read out[n] if needed.
  void operator()(const int32_t* in, int32_t* out, int n) {
    const int nb = (n + kBlock - 1) / kBlock;
    block_sums_.resize(nb + 1);
    int32_t* sums = block_sums_.data();
    ODEM_FOR(in, sums)
    for (int b = 0; b < nb; ++b) {
      const int lo = b * kBlock, hi = lo + kBlock < n ? lo + kBlock : n;
      int32_t s = 0;
      for (int k = lo; k < hi; ++k) s += in[k];
      sums[b] = s;
    }
    ODEM_SERIAL(sums) {
      int32_t running = 0;
      for (int b = 0; b < nb; ++b) {
        const int32_t s = sums[b];
        sums[b] = running;
        running += s;
      }
      sums[nb] = running;
    }
    ODEM_FOR(in, out, sums)
    for (int b = 0; b < nb; ++b) {
      const int lo = b * kBlock, hi = lo + kBlock < n ? lo + kBlock : n;
      int32_t running = sums[b];
      for (int k = lo; k < hi; ++k) {
        out[k] = running;
        running += in[k];
      }
      if (b == nb - 1) out[n] = running;
    }
    if (n == 0) write_to_device<int32_t>(out, 0);
  }

  std::size_t bytes() const { return block_sums_.bytes(); }

 private:
  static constexpr int kBlock = 512;
  DeviceArray<int32_t> block_sums_;
};

}  // namespace odem
