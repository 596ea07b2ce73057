#include "robosched/drivers/open_driver.hpp"

#include <dlfcn.h>

#include <stdexcept>

#include "robosched/drivers/tcp_driver.hpp"

namespace robosched::drivers {
namespace {

/// Owns the library handle; closes it after the driver is gone.
struct LibraryHandle {
  explicit LibraryHandle(void* h) : handle(h) {}
  ~LibraryHandle() {
    if (handle != nullptr) ::dlclose(handle);
  }
  LibraryHandle(const LibraryHandle&) = delete;
  LibraryHandle& operator=(const LibraryHandle&) = delete;
  void* handle;
};

/// A plugin's driver, keeping its library loaded; deletes the driver before the library.
class PluginDriver final : public RobotDriver {
 public:
  PluginDriver(std::unique_ptr<LibraryHandle> library, std::unique_ptr<RobotDriver> driver,
               std::string spec)
      : library_(std::move(library)), driver_(std::move(driver)), spec_(std::move(spec)) {}
  ~PluginDriver() override { driver_.reset(); }  // Members die in reverse order anyway.

  std::string Describe() const override { return spec_ + " (" + driver_->Describe() + ")"; }
  RobotHello Connect(std::chrono::milliseconds timeout) override {
    return driver_->Connect(timeout);
  }
  void Send(const RobotCommand& command) override { driver_->Send(command); }
  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) override {
    return driver_->Poll(timeout);
  }
  void Close() noexcept override { driver_->Close(); }

 private:
  std::unique_ptr<LibraryHandle> library_;  // Declared first: destroyed last.
  std::unique_ptr<RobotDriver> driver_;
  std::string spec_;
};

std::string DlError() {
  const char* e = ::dlerror();
  return e != nullptr ? e : "unknown dlopen error";
}

std::unique_ptr<RobotDriver> OpenPlugin(const std::string& spec) {
  std::string path = spec.substr(std::string("plugin:").size());
  std::string config;
  if (const auto q = path.find('?'); q != std::string::npos) {
    config = path.substr(q + 1);
    path = path.substr(0, q);
  }
  if (path.empty())
    throw std::invalid_argument("bad driver spec '" + spec +
                                "': no library path (expected plugin:PATH.so[?CONFIG])");
  ::dlerror();
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr)
    throw std::runtime_error("cannot load driver plugin '" + path + "': " + DlError());
  auto library = std::make_unique<LibraryHandle>(handle);
  ::dlerror();
  void* abi_sym = ::dlsym(handle, "robosched_driver_abi");
  if (abi_sym == nullptr)
    throw std::runtime_error("driver plugin '" + path +
                             "' does not export robosched_driver_abi (is it a robosched driver "
                             "plugin? see docs/drivers.md): " +
                             DlError());
  void* create_sym = ::dlsym(handle, "robosched_create_driver");
  if (create_sym == nullptr)
    throw std::runtime_error(
        "driver plugin '" + path +
        "' does not export robosched_create_driver (see docs/drivers.md): " + DlError());
  const auto abi = reinterpret_cast<RoboschedDriverAbiFn>(abi_sym);
  const auto create = reinterpret_cast<RoboschedCreateDriverFn>(create_sym);
  const int version = abi();
  if (version != kDriverAbiVersion)
    throw std::runtime_error("driver plugin '" + path + "' was built for driver ABI " +
                             std::to_string(version) + ", this robosched loads ABI " +
                             std::to_string(kDriverAbiVersion) + "; rebuild the plugin");
  std::unique_ptr<RobotDriver> driver(create(config.c_str()));
  if (!driver)
    throw std::runtime_error("driver plugin '" + path +
                             "': robosched_create_driver returned no driver for config '" + config +
                             "'");
  return std::make_unique<PluginDriver>(std::move(library), std::move(driver), spec);
}

}  // namespace

std::unique_ptr<RobotDriver> OpenDriver(const std::string& spec) {
  if (spec.rfind("tcp://", 0) == 0) return std::make_unique<TcpDriver>(ParseTcpSpec(spec));
  if (spec.rfind("plugin:", 0) == 0) return OpenPlugin(spec);
  throw std::invalid_argument("unknown driver spec '" + spec +
                              "': expected tcp://HOST:PORT[?timeout_ms=N] or "
                              "plugin:PATH.so[?CONFIG]");
}

}  // namespace robosched::drivers
