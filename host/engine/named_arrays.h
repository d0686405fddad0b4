// Host-side access to the engine's device arrays by their checkpoint names (the for_each_array
// of NeighborList, WallList, BondArrays, ...): the moves between MPI ranks (rank_migration.cpp)
// and the rank-independent checkpoints (checkpoint_state.cpp) read and write them on the host.
#pragma once
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "kernels/core/device_array.h"

namespace odem {

// The array `name` of o.for_each_array (a DeviceArray<T>); logic_error if there is none.
template <class T, class Owner>
DeviceArray<T>& array_named(Owner& o, const std::string& name) {
  DeviceArray<T>* found = nullptr;
  o.for_each_array([&](const std::string& n, auto& a) {
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, DeviceArray<T>>)
      if (n == name) found = &a;
  });
  if (!found) throw std::logic_error("no device array " + name);
  return *found;
}

// The first n values of a device array, on the host.
template <class T>
std::vector<T> host_copy(const DeviceArray<T>& a, std::size_t n) {
  std::vector<T> h(n);
  a.download(h.data(), n);
  return h;
}

}  // namespace odem
