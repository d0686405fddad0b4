// DeviceArray<T>: one contiguous array in the memory of the execution device, resident for the
// whole run. In the CPU build the "device" is the host; in the offload builds the array comes from
// omp_target_alloc on the selected device and kernels receive its raw device pointer. Host copies
// are explicit (upload/download) and only made for set-up, output and diagnostics.
#pragma once
#include <omp.h>

#include <cstddef>
#include <utility>

namespace odem {

// The device all arrays and kernels use. The offload builds default to device 0 when present;
// `--device host` (select_host_device) makes them run on the initial device, i.e. the CPU.
int execution_device();
void select_execution_device(int device);
bool execution_device_is_host();

// Raw copies between host memory and device memory of the execution device.
void copy_host_to_device(void* device_dst, const void* host_src, std::size_t bytes);
void copy_device_to_host(void* host_dst, const void* device_src, std::size_t bytes);
void* device_allocate(std::size_t bytes);
void device_free(void* p);

// One element read back from the device (a scalar such as a count or a flag).
template <class T>
T read_from_device(const T* device_ptr) {
  T value;
  copy_device_to_host(&value, device_ptr, sizeof(T));
  return value;
}
template <class T>
void write_to_device(T* device_ptr, const T& value) {
  copy_host_to_device(device_ptr, &value, sizeof(T));
}

template <class T>
class DeviceArray {
 public:
  DeviceArray() = default;
  explicit DeviceArray(std::size_t n) { resize(n); }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  DeviceArray(DeviceArray&& o) noexcept { swap(o); }
  DeviceArray& operator=(DeviceArray&& o) noexcept {
    swap(o);
    return *this;
  }
  ~DeviceArray() { release(); }

  // Size n; contents are kept only when no reallocation is needed. The first allocation is
  // exact; a regrowth takes 1/16 slack: the per-slot arrays follow the pair count, which changes
  // by well under that between rebuilds of a dense bed, and the slack is memory held all run long.
  void resize(std::size_t n) {
    if (n > capacity_) {
      const bool regrowth = data_ != nullptr;
      release();
      const std::size_t cap = regrowth ? n + n / 16 + 16 : n;
      data_ = static_cast<T*>(device_allocate(cap * sizeof(T)));
      capacity_ = cap;
    }
    size_ = n;
  }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t bytes() const { return capacity_ * sizeof(T); }
  T* data() { return data_; }
  const T* data() const { return data_; }

  void upload(const T* host, std::size_t n, std::size_t offset = 0) {
    if (n) copy_host_to_device(data_ + offset, host, n * sizeof(T));
  }
  void download(T* host, std::size_t n, std::size_t offset = 0) const {
    if (n) copy_device_to_host(host, data_ + offset, n * sizeof(T));
  }
  void swap(DeviceArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

 private:
  void release() {
    if (!data_) return;
    device_free(data_);
    data_ = nullptr;
    size_ = capacity_ = 0;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace odem
