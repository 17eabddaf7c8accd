#include "clients/viewer/viewer_bundle.h"

// The assembler copies the bundle's bytes into read-only data; CMake
// rebuilds this file whenever the bundle changes (OBJECT_DEPENDS).
__asm__(
    ".section .rodata\n"
    ".balign 16\n"
    ".globl auvhunt_viewer_bundle_begin\n"
    ".hidden auvhunt_viewer_bundle_begin\n"
    "auvhunt_viewer_bundle_begin:\n"
    ".incbin \"" AUVHUNT_VIEWER_BUNDLE
    "\"\n"
    ".globl auvhunt_viewer_bundle_end\n"
    ".hidden auvhunt_viewer_bundle_end\n"
    "auvhunt_viewer_bundle_end:\n"
    ".byte 0\n"
    ".previous\n");

extern "C" const char auvhunt_viewer_bundle_begin[];
extern "C" const char auvhunt_viewer_bundle_end[];

namespace auvhunt::viewer {

std::string_view ViewerBundle() {
  return std::string_view(
      auvhunt_viewer_bundle_begin,
      static_cast<size_t>(auvhunt_viewer_bundle_end - auvhunt_viewer_bundle_begin));
}

}  // namespace auvhunt::viewer
