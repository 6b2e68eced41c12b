/* Preloaded by tools/test.sh --sanitize (build-sanitize/lib/libskin_keep_loaded.so): opens the
 * Vulkan driver and the validation layer with RTLD_NODELETE | RTLD_LOCAL, so the loader's later
 * dlclose does not unmap them and LeakSanitizer, which runs at exit, can name their frames (and
 * lsan.supp suppress their own leaks). RTLD_LOCAL: no Vulkan entry point is interposed (preloading
 * the layer itself would put its vkEnumerateInstanceExtensionProperties in front of the loader's). */
#define _GNU_SOURCE
#include <dlfcn.h>

__attribute__((constructor)) static void skin_keep_loaded(void) {
    static const char* const names[] = {"libvulkan_lvp.so", "libVkLayer_khronos_validation.so"};
    for (unsigned i = 0; i < sizeof names / sizeof names[0]; ++i) dlopen(names[i], RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
}
