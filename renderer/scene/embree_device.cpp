#include "renderer/scene/embree_device.h"

#include <cstdio>
#include <mutex>
#include <stdexcept>

namespace mist {
namespace {

std::mutex g_error_mutex;
std::string g_last_error;

void on_embree_error(void* /*user*/, RTCError code, const char* message) {
    std::lock_guard lock(g_error_mutex);
    g_last_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
    std::fprintf(stderr, "mist: %s\n", g_last_error.c_str());
}

}  // namespace

RTCDevice embree_device() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d) throw std::runtime_error("cannot create the Embree device");
        rtcSetDeviceErrorFunction(d, on_embree_error, nullptr);
        return d;
    }();
    return device;
}

void throw_on_embree_error(const char* what) {
    std::lock_guard lock(g_error_mutex);
    if (g_last_error.empty()) return;
    std::string msg = std::string(what) + ": " + g_last_error;
    g_last_error.clear();
    throw std::runtime_error(msg);
}

}  // namespace mist
