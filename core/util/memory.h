#pragma once
// Hints about large buffers that are filled once, front to back.

#include <cstddef>

namespace boresight {

// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages
// when they are first written (Linux transparent huge pages in "madvise" mode; elsewhere, or
// for small buffers, nothing). A fresh 4 KiB page costs a fault on first write; a line cloud
// writes hundreds of megabytes. Only a hint: the contents and the result never change.
void AdviseHugePages(void* data, std::size_t bytes);

// Gives the whole pages inside [data, data + bytes) back to the kernel (they read as zeros
// afterwards): for the unused tail of a buffer that stays allocated. Elsewhere than on Linux,
// nothing.
void ReleasePages(void* data, std::size_t bytes);

}  // namespace boresight
