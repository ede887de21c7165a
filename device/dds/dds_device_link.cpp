#include "hsc/device/dds/dds_device_link.hpp"

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <semaphore>
#include <thread>

#include "device_topicsPubSubTypes.h"
#include "hsc/base/spsc_ring.hpp"
#include "hsc/base/triple_buffer.hpp"
#include "hsc/device/dds/dds_entities.hpp"
#include "hsc/device/dds/idl_conversions.hpp"
#include "hsc/device/dds/participant_factory.hpp"
#include "hsc/device/dds/topic_qos.hpp"
#include "hsc/device/real_time.hpp"

namespace hsc::device {

using eprosima::fastrtps::types::ReturnCode_t;
using WallClock = std::chrono::steady_clock;

struct DdsDeviceLink::Impl {
  // What the receiving threads share with the app thread (guarded by mutex).
  struct Shared {
    DeviceStatus status;
    bool have_status = false;
    bool alive = false;
    LinkHealth health;
    std::uint64_t awaiting_seq = 0;  // lockstep: the step waiting for its reply (0: none)
    bool reply_ready = false;
    DeviceSampleBatch reply;
    DeviceSampleBatch pending;  // real time: samples not yet taken
  };

  class SamplesListener final : public fdds::DataReaderListener {
   public:
    explicit SamplesListener(Impl& impl) : impl_(impl) {}
    void on_data_available(fdds::DataReader* reader) override {
      fdds::SampleInfo info;
      while (reader->take_next_sample(&wire_, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) impl_.OnSamples(wire_);
      }
    }

   private:
    Impl& impl_;
    idl::DeviceSamples wire_;
  };

  class StatusListener final : public fdds::DataReaderListener {
   public:
    explicit StatusListener(Impl& impl) : impl_(impl) {}
    void on_data_available(fdds::DataReader* reader) override {
      fdds::SampleInfo info;
      while (reader->take_next_sample(&wire_, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) impl_.OnStatus(wire_);
      }
    }
    void on_liveliness_changed(fdds::DataReader*,
                               const fdds::LivelinessChangedStatus& status) override {
      impl_.OnLiveliness(status.alive_count > 0);
    }

   private:
    Impl& impl_;
    idl::DeviceStatus wire_;
  };

  explicit Impl(const DdsDeviceLinkOptions& o)
      : options(o), samples_listener(*this), status_listener(*this) {
    // Real time: Fast DDS's receive and event threads, made with the participant, inherit
    // SCHED_FIFO (below the filter thread) when the system allows it, so that a CPU-heavy
    // program beside the station cannot hold back the device's samples and status.
    std::optional<ScopedSchedFifo> real_time;
    if (!options.lockstep) real_time.emplace(kLinkDdsPriority);
    participant = CreateParticipant(options.profile, options.domain_id);
    const DeviceTopics topics = MakeDeviceTopics(*participant, "the device link");
    fdds::Publisher& publisher = *topics.publisher;
    fdds::Subscriber& subscriber = *topics.subscriber;
    const TopicTiming& t = options.timing;
    command_writer = MakeWriter(publisher, *topics.command, FilterCommandWriterQos(publisher, t));
    task_writer = MakeWriter(publisher, *topics.task_state, TaskStateWriterQos(publisher));
    input_writer = MakeWriter(publisher, *topics.handle_input, TaskStateWriterQos(publisher));
    control_writer = MakeWriter(publisher, *topics.control, DeviceControlWriterQos(publisher, t));
    samples_reader = MakeReader(subscriber, *topics.samples, DeviceSamplesReaderQos(subscriber, t),
                                &samples_listener, fdds::StatusMask::data_available());
    status_reader = MakeReader(
        subscriber, *topics.status, DeviceStatusReaderQos(subscriber, t), &status_listener,
        fdds::StatusMask::data_available() << fdds::StatusMask::liveliness_changed());
    if (!options.lockstep) sender = std::thread([this] { SendQueued(); });
  }

  ~Impl() {
    if (sender.joinable()) {
      stopping = true;
      wake.release();
      sender.join();
    }
    samples_reader->set_listener(nullptr);
    status_reader->set_listener(nullptr);
    participant.reset();
  }

  void OnSamples(const idl::DeviceSamples& wire) {
    {
      const std::lock_guard lock(mutex);
      if (FromIdl(wire, scratch) != WireError::kOk) {
        ++shared.health.replies_invalid;
        PublishLocked();
        return;
      }
      if (options.lockstep) {
        if (shared.awaiting_seq != 0 && scratch.seq == shared.awaiting_seq) {
          shared.reply = scratch;
          shared.reply_ready = true;
        } else {
          ++shared.health.replies_late;
          PublishLocked();
          return;
        }
      } else {
        DeviceSampleBatch& pending = shared.pending;
        pending.seq = scratch.seq;
        pending.incarnation_id = scratch.incarnation_id;
        const std::uint32_t room = kMaxSamplesPerBatch - pending.count;
        const std::uint32_t n = std::min(room, scratch.count);
        std::copy_n(scratch.samples.begin(), n, pending.samples.begin() + pending.count);
        pending.count += n;
        if (n < scratch.count) {
          ++shared.health.batches_dropped;
          PublishLocked();
        }
      }
    }
    changed.notify_all();
  }

  void OnStatus(const idl::DeviceStatus& wire) {
    {
      const std::lock_guard lock(mutex);
      DeviceStatus status;
      if (FromIdl(wire, status) != WireError::kOk) return;
      if (status.incarnation_id != shared.health.incarnation_id) {
        shared.health.incarnation_id = status.incarnation_id;
        ++shared.health.incarnations_seen;
      }
      shared.status = status;
      shared.have_status = true;
      shared.alive = true;
      shared.health.connected = true;
      reachable = LinkResult::kOk;
      PublishLocked();
    }
    changed.notify_all();
  }

  void OnLiveliness(bool alive) {
    {
      const std::lock_guard lock(mutex);
      if (shared.alive && !alive) ++shared.health.lost_count;
      shared.alive = alive && shared.have_status;
      shared.health.connected = shared.alive;
      if (shared.have_status) reachable = shared.alive ? LinkResult::kOk : LinkResult::kDeviceLost;
      PublishLocked();
    }
    changed.notify_all();
  }

  // Real time: the sender thread writes what the app thread queued (Fast DDS's write
  // allocates, so it never runs on the app's filter thread).
  void SendQueued() {
    TrySchedFifo(kLinkSenderPriority);  // the filter thread's commands go out through here
    idl::FilterCommand command_out;
    idl::TaskState task_out;
    FilterCommand command;
    core::TaskState task;
    idl::HandleInput input_out;
    HandleInput input;
    while (!stopping.load()) {
      wake.try_acquire_for(std::chrono::milliseconds(50));
      while (outbox.TryPop(&command)) {
        ToIdl(command, command_out);
        command_writer->write(&command_out);
      }
      if (task_outbox.TryReadNew(&task)) {
        ToIdl(task, task_out);
        task_writer->write(&task_out);
      }
      if (input_outbox.TryReadNew(&input)) {
        ToIdl(input, input_out);
        input_writer->write(&input_out);
      }
    }
  }

  bool WritersMatched() const {
    fdds::PublicationMatchedStatus command;
    fdds::PublicationMatchedStatus control;
    command_writer->get_publication_matched_status(command);
    control_writer->get_publication_matched_status(control);
    return command.current_count > 0 && control.current_count > 0;
  }

  // The newest status and health for Status() and Health(), which read them without the lock
  // (they run on the filter thread every period). Lock held: the writers take turns under it.
  void PublishLocked() {
    status_out.Publish(shared.status);
    health_out.Publish(shared.health);
  }

  // For calls that need a live device: kOk, kNotConnected or kDeviceLost. Lock held.
  LinkResult Reachable() const {
    if (shared.health.incarnations_seen == 0) return LinkResult::kNotConnected;
    return shared.alive ? LinkResult::kOk : LinkResult::kDeviceLost;
  }

  DdsDeviceLinkOptions options;
  SamplesListener samples_listener;
  StatusListener status_listener;
  ParticipantPtr participant;
  fdds::DataWriter* command_writer = nullptr;
  fdds::DataWriter* task_writer = nullptr;
  fdds::DataWriter* input_writer = nullptr;
  fdds::DataWriter* control_writer = nullptr;
  fdds::DataReader* samples_reader = nullptr;
  fdds::DataReader* status_reader = nullptr;

  mutable std::mutex mutex;
  std::condition_variable changed;
  Shared shared;
  DeviceSampleBatch scratch;                    // guarded by mutex
  base::TripleBuffer<DeviceStatus> status_out;  // written under mutex, read by Status()
  base::TripleBuffer<LinkHealth> health_out;    // written under mutex, read by Health()
  DeviceStatus status_read;                     // Status()'s thread only
  LinkHealth health_read;                       // Health()'s thread only

  // Real time: app thread -> sender thread (single writer each, never blocking).
  std::atomic<LinkResult> reachable{LinkResult::kNotConnected};
  std::atomic<std::uint64_t> commands_sent{0};
  std::atomic<std::uint64_t> commands_dropped{0};
  base::SpscRing<FilterCommand> outbox{64};
  base::TripleBuffer<core::TaskState> task_outbox;
  base::TripleBuffer<HandleInput> input_outbox;  // the input's thread -> sender thread
  std::counting_semaphore<> wake{0};
  std::atomic<bool> stopping{false};
  std::thread sender;

  // App thread only.
  std::uint64_t next_command_id =
      static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  idl::FilterCommand command_wire;
  idl::TaskState task_wire;
  idl::DeviceControl control_wire;

  // The input's thread only (lockstep).
  idl::HandleInput input_wire;
};

DdsDeviceLink::DdsDeviceLink(const DdsDeviceLinkOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}

DdsDeviceLink::~DdsDeviceLink() = default;

bool DdsDeviceLink::lockstep() const {
  return impl_->options.lockstep;
}

LinkResult DdsDeviceLink::WaitForDevice(std::chrono::milliseconds timeout) {
  const auto deadline = WallClock::now() + timeout;
  while (true) {
    // Fast DDS's own locks are taken outside ours: its threads call us holding them.
    const bool matched = impl_->WritersMatched();
    {
      const std::lock_guard lock(impl_->mutex);
      if (matched && impl_->shared.have_status && impl_->shared.alive) return LinkResult::kOk;
    }
    if (WallClock::now() >= deadline) return LinkResult::kTimeout;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

ControlAck DdsDeviceLink::SendControl(const DeviceControl& control,
                                      std::chrono::milliseconds timeout) {
  ControlAck ack;
  ack.command_id = ++impl_->next_command_id;
  {
    const std::lock_guard lock(impl_->mutex);
    ack.result = impl_->Reachable();
    if (ack.result != LinkResult::kOk) return ack;
  }
  DeviceControl sent = control;
  sent.command_id = ack.command_id;
  ToIdl(sent, impl_->control_wire);
  impl_->control_writer->write(&impl_->control_wire);
  std::unique_lock lock(impl_->mutex);
  const bool acked = impl_->changed.wait_for(lock, timeout, [&] {
    return impl_->shared.status.last_acked_command_id == ack.command_id || !impl_->shared.alive;
  });
  if (impl_->shared.status.last_acked_command_id == ack.command_id) {
    ack.result = impl_->shared.status.last_command_ok ? LinkResult::kOk : LinkResult::kRefused;
    ack.reason = impl_->shared.status.last_command_reason;
  } else {
    ack.result = acked ? LinkResult::kDeviceLost : LinkResult::kTimeout;
  }
  return ack;
}

LinkResult DdsDeviceLink::Step(const FilterCommand& command, DeviceSampleBatch* reply,
                               std::chrono::milliseconds timeout) {
  if (!impl_->options.lockstep) return LinkResult::kWrongMode;
  {
    const std::lock_guard lock(impl_->mutex);
    const LinkResult reachable = impl_->Reachable();
    if (reachable != LinkResult::kOk) return reachable;
    impl_->shared.awaiting_seq = command.seq;
    impl_->shared.reply_ready = false;
    ++impl_->shared.health.commands_sent;
    impl_->PublishLocked();
  }
  ToIdl(command, impl_->command_wire);
  impl_->command_writer->write(&impl_->command_wire);
  std::unique_lock lock(impl_->mutex);
  impl_->changed.wait_for(lock, timeout,
                          [&] { return impl_->shared.reply_ready || !impl_->shared.alive; });
  impl_->shared.awaiting_seq = 0;
  if (impl_->shared.reply_ready) {
    impl_->shared.reply_ready = false;
    *reply = impl_->shared.reply;
    return LinkResult::kOk;
  }
  ++impl_->shared.health.replies_missing;
  impl_->PublishLocked();
  return impl_->shared.alive ? LinkResult::kTimeout : LinkResult::kDeviceLost;
}

LinkResult DdsDeviceLink::SendCommand(const FilterCommand& command) {
  if (impl_->options.lockstep) return LinkResult::kWrongMode;
  const LinkResult reachable = impl_->reachable.load();
  if (reachable != LinkResult::kOk) return reachable;
  if (impl_->outbox.TryPush(command)) {
    impl_->commands_sent.fetch_add(1, std::memory_order_relaxed);
  } else {
    impl_->commands_dropped.fetch_add(1, std::memory_order_relaxed);
  }
  impl_->wake.release();
  return LinkResult::kOk;
}

bool DdsDeviceLink::SendHandleInput(const HandleInput& input) {
  if (impl_->options.lockstep) {
    // No sender thread in lockstep: the input's own thread writes (its own wire sample).
    ToIdl(input, impl_->input_wire);
    impl_->input_writer->write(&impl_->input_wire);
    return true;
  }
  impl_->input_outbox.Publish(input);
  impl_->wake.release();
  return true;
}

void DdsDeviceLink::SendTaskState(const core::TaskState& state) {
  if (impl_->options.lockstep) {
    ToIdl(state, impl_->task_wire);
    impl_->task_writer->write(&impl_->task_wire);
    return;
  }
  impl_->task_outbox.Publish(state);
  impl_->wake.release();
}

std::uint32_t DdsDeviceLink::TakeSamples(DeviceSampleBatch* batch) {
  std::unique_lock lock(impl_->mutex, std::try_to_lock);
  if (!lock.owns_lock()) {
    batch->count = 0;
    return 0;
  }
  DeviceSampleBatch& pending = impl_->shared.pending;
  batch->seq = pending.seq;
  batch->incarnation_id = pending.incarnation_id;
  batch->count = pending.count;
  std::copy_n(pending.samples.begin(), pending.count, batch->samples.begin());
  pending.count = 0;
  return batch->count;
}

DeviceStatus DdsDeviceLink::Status() const {
  impl_->status_out.TryReadNew(&impl_->status_read);
  return impl_->status_read;
}

LinkHealth DdsDeviceLink::Health() const {
  impl_->health_out.TryReadNew(&impl_->health_read);
  LinkHealth health = impl_->health_read;
  health.commands_sent += impl_->commands_sent.load();
  health.commands_dropped = impl_->commands_dropped.load();
  return health;
}

}  // namespace hsc::device
