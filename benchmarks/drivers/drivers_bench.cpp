// Robot drivers: the latency of a command and its event on loopback, and events per second
// through the protocol and the driver.
#include <benchmark/benchmark.h>

#include <asio.hpp>
#include <chrono>
#include <thread>

#include "robosched/drivers/fake_robot.hpp"
#include "robosched/drivers/protocol.hpp"
#include "robosched/drivers/tcp_driver.hpp"

namespace {

using namespace std::chrono_literals;
using namespace robosched;
using namespace robosched::drivers;

RobotCommand Follow(std::uint64_t id, int samples, std::int64_t duration_ns) {
  RobotCommand c;
  c.id = id;
  c.label = "bench";
  c.duration_ns = duration_ns;
  for (int i = 0; i < samples; ++i) {
    decltype(RobotCommand::samples)::value_type s;
    s.t_ns = samples == 1 ? duration_ns : duration_ns * i / (samples - 1);
    s.pose.position = Eigen::Vector3d(0.4 + 1e-3 * i, -0.2, 0.3);
    c.samples.push_back(s);
  }
  return c;
}

/// A zero-duration follow sent to the in-process fake robot until its `done` comes back: one
/// command/event round trip on loopback (plus `started`).
void BM_FollowDoneRoundTrip(benchmark::State& state) {
  FakeRobot robot(FakeRobotOptions{});
  robot.Start();
  TcpDriver driver(ParseTcpSpec(robot.spec()));
  driver.Connect(2000ms);
  std::uint64_t id = 0;
  for (auto _ : state) {
    driver.Send(Follow(++id, 1, 0));
    for (;;) {
      const auto e = driver.Poll(1000ms);
      if (!e) {
        state.SkipWithError("no event within 1 s");
        return;
      }
      if (e->kind == RobotEvent::Kind::kDone) break;
    }
  }
  state.SetItemsProcessed(state.iterations());
  driver.Close();
  robot.Stop();
}
BENCHMARK(BM_FollowDoneRoundTrip)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_EncodeDecodeFollow(benchmark::State& state) {
  const RobotCommand c = Follow(1, static_cast<int>(state.range(0)), 10'000'000'000);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string line = Encode(c);
    bytes += line.size();
    benchmark::DoNotOptimize(DecodeClientMessage(line));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeDecodeFollow)->Arg(1)->Arg(100)->Arg(1000);

void BM_DecodeEvent(benchmark::State& state) {
  RobotEvent e;
  e.kind = RobotEvent::Kind::kStopped;
  e.command = 12;
  e.progress_ns = 1'234'567'890;
  e.sample = 17;
  e.gripper_done = 1;
  e.reason = "stop requested";
  const std::string line = Encode(e);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeRobotMessage(line));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeEvent);

/// A local peer floods progress events (of distinct commands, so none coalesce) as fast as it
/// can; the driver reads, decodes and queues them (dropping progress beyond the bound) while
/// Poll hands them out: events handled per second end to end over loopback.
void BM_DriverEventIntake(benchmark::State& state) {
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor(io, {asio::ip::make_address("127.0.0.1"), 0});
  const auto port = acceptor.local_endpoint().port();
  std::atomic<bool> stop{false};
  std::thread peer([&] {
    asio::ip::tcp::socket s(io);
    acceptor.accept(s);
    const std::string hello =
        "{\"v\":1,\"type\":\"hello\",\"robot\":\"flood\",\"last_done\":0,\"active\":null,"
        "\"active_progress_ns\":0,\"active_gripper_done\":0,\"moving\":false,"
        "\"estopped\":false}\n";
    asio::write(s, asio::buffer(hello));
    std::string batch;
    for (int i = 0; i < 1000; ++i)
      batch += "{\"v\":1,\"type\":\"progress\",\"command\":" + std::to_string(i) +
               ",\"progress_ns\":" + std::to_string(i * 1000) + ",\"sample\":" + std::to_string(i) +
               "}\n";
    asio::error_code ec;
    while (!stop && !ec) asio::write(s, asio::buffer(batch), ec);
  });
  TcpDriverOptions o = ParseTcpSpec("tcp://127.0.0.1:" + std::to_string(port));
  o.max_queued_events = 1 << 16;
  TcpDriver driver(o);
  driver.Connect(2000ms);
  const std::size_t before = driver.received_events();
  for (auto _ : state) {
    const auto e = driver.Poll(1000ms);
    if (!e) {
      state.SkipWithError("no event");
      break;
    }
    benchmark::DoNotOptimize(e->sample);
  }
  // Items: events decoded and queued (or dropped as surplus progress), not Poll calls.
  state.SetItemsProcessed(static_cast<std::int64_t>(driver.received_events() - before));
  state.counters["delivered"] = static_cast<double>(state.iterations());
  stop = true;
  driver.Close();
  peer.join();
}
BENCHMARK(BM_DriverEventIntake)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
