// Typed writers and readers over the generated PubSubTypes (RAII), with the QoS of their topic's
// row in the table (qos.hpp) applied to both ends.
//
//   corvus::dds::Participant p({.name = "sim"});
//   corvus::dds::Writer clock(p, corvus::dds::topics::sim_clock);
//   corvus::msg::Clock msg;  // reuse one message: publishing does not allocate beyond Fast DDS
//   msg.header().step(k);
//   clock.publish(msg);
//
//   corvus::dds::Reader config(p, corvus::dds::topics::fsw_config);
//   corvus::msg::FswConfig c;
//   if (config.wait_for_data(50ms) && config.take(c)) { ... }
//
// Callbacks run on Fast DDS threads: they must not block for long, and must not create or
// destroy endpoints (deleting an endpoint waits for its callbacks under the participant's lock).
// Endpoints are neither copyable nor movable (Fast DDS holds a pointer to their listener); hold
// them in std::optional or std::unique_ptr when needed.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/qos.hpp"
#include "nodes/dds/status.hpp"
#include "nodes/dds/topics.hpp"

namespace corvus::dds {

namespace detail {

/// The generated type support with every decoding failure caught. fastddsgen's deserialize lets
/// fastcdr's BadParamException (a boolean byte other than 0 or 1, a bad enum) escape, which would
/// end the node inside take(); here such a sample, like a truncated one, is refused (Fast DDS then
/// drops it) and counted, with the last reason, for the topic's readers in this process.
template <class PubSubT>
class CheckedPubSubType final : public PubSubT {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      if (PubSubT::deserialize(payload, data)) return true;
      refuse("the payload ends before the message does");
    } catch (const std::exception& e) {
      refuse(e.what());
    } catch (...) {
      refuse("the deserializer failed");
    }
    return false;
  }

  static std::uint64_t refused() { return refused_.load(std::memory_order_acquire); }
  static std::string last_reason() {
    std::lock_guard lock(reason_mutex_);
    return last_reason_;
  }

 private:
  static void refuse(const char* reason) {
    {
      std::lock_guard lock(reason_mutex_);
      last_reason_ = reason;
    }
    refused_.fetch_add(1, std::memory_order_release);
  }
  static inline std::atomic<std::uint64_t> refused_{0};
  static inline std::mutex reason_mutex_;
  static inline std::string last_reason_;
};


// Reports a repeated failure at 1, 2, 4, 8, ... occurrences, so a broken link cannot flood the
// log while the first failure is always seen.
inline bool should_report(std::uint64_t count) {
  return (count & (count - 1)) == 0;
}

inline eprosima::fastrtps::Duration_t to_fastdds(std::chrono::nanoseconds d) {
  if (d.count() <= 0) return eprosima::fastrtps::Duration_t(0, 0);
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(d.count() / 1'000'000'000),
                                        static_cast<std::uint32_t>(d.count() % 1'000'000'000));
}

// Matched-count bookkeeping shared by both endpoint kinds.
class MatchCounter {
 public:
  void set(int count) {
    {
      std::lock_guard lock(mutex_);
      count_ = count;
    }
    cv_.notify_all();
  }
  int get() const {
    std::lock_guard lock(mutex_);
    return count_;
  }
  bool wait_for(int at_least, std::chrono::nanoseconds timeout) const {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= at_least; });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  int count_ = 0;
};

}  // namespace detail

struct WriterOptions {
  QosOverrides qos;
  std::function<void(const eprosima::fastdds::dds::PublicationMatchedStatus&)> on_matched;
  std::function<void(const eprosima::fastdds::dds::OfferedDeadlineMissedStatus&)>
      on_deadline_missed;
  std::function<void(const eprosima::fastdds::dds::LivelinessLostStatus&)> on_liveliness_lost;
};

template <class PubSubT>
class Writer {
 public:
  using PubSubType = PubSubT;
  using Message = typename PubSubT::type;

  /// Throws DdsError with one line if the topic or the writer cannot be created.
  Writer(Participant& participant, const Topic<PubSubT>& topic, WriterOptions options = {})
      : core_(participant.core()),
        info_(topic.info),
        qos_(resolve_qos(topic.info.qos, options.qos)),
        options_(std::move(options)),
        listener_(*this) {
    namespace fdds = eprosima::fastdds::dds;
    fdds::Topic& t =
        core_->topic(info_, [] {
          return static_cast<fdds::TopicDataType*>(new detail::CheckedPubSubType<PubSubT>());
        });
    fdds::StatusMask mask = fdds::StatusMask::none();
    mask << fdds::StatusMask::publication_matched() << fdds::StatusMask::offered_incompatible_qos()
         << fdds::StatusMask::offered_deadline_missed() << fdds::StatusMask::liveliness_lost();
    std::lock_guard lock(core_->mutex());
    writer_ = core_->publisher().create_datawriter(&t, writer_qos(qos_), &listener_, mask);
    if (writer_ == nullptr) {
      throw DdsError("create_datawriter on " + std::string(info_.name) + " (" + describe(qos_) +
                     ") failed");
    }
  }

  ~Writer() {
    std::lock_guard lock(core_->mutex());
    if (core_->closed() || writer_ == nullptr) return;  // the participant deleted it already
    if (const ReturnCode rc = core_->publisher().delete_datawriter(writer_); !succeeded(rc)) {
      report_error("delete_datawriter on " + std::string(info_.name) + " failed (" +
                   std::string(return_code_name(rc)) + ")");
    }
  }

  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes one sample. False (and a one-line report) if Fast DDS refuses it, the sample does
  /// not serialize (e.g. a sequence over its bound that overflows the payload), or the
  /// participant is closed.
  bool publish(const Message& message) {
    if (core_->closed()) return fail("participant closed");
    ReturnCode rc;
    try {
      // Fast DDS takes void*; it only reads the sample.
      rc = writer_->write(const_cast<Message*>(&message), eprosima::fastdds::dds::HANDLE_NIL);
    } catch (const std::exception& e) {
      return fail(e.what());
    }
    if (!succeeded(rc)) return fail(return_code_name(rc));
    return true;
  }

  int matched_readers() const { return matched_.get(); }
  /// True once at least `count` readers are matched, false after `timeout`.
  bool wait_for_readers(int count, std::chrono::nanoseconds timeout) const {
    return matched_.wait_for(count, timeout);
  }
  /// For RELIABLE writers: true once every matched reader acknowledged every sample.
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
    if (core_->closed()) return false;
    return succeeded(writer_->wait_for_acknowledgments(detail::to_fastdds(timeout)));
  }

  const TopicInfo& topic() const { return info_; }
  const QosSpec& qos() const { return qos_; }
  std::uint64_t failures() const { return failures_.load(); }
  eprosima::fastdds::dds::DataWriter& native() { return *writer_; }

 private:
  class Listener : public eprosima::fastdds::dds::DataWriterListener {
   public:
    explicit Listener(Writer& w) : w_(w) {}
    void on_publication_matched(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      w_.matched_.set(s.current_count);
      if (w_.options_.on_matched) w_.options_.on_matched(s);
    }
    void on_offered_deadline_missed(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& s) override {
      if (w_.options_.on_deadline_missed) w_.options_.on_deadline_missed(s);
    }
    void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                            const eprosima::fastdds::dds::LivelinessLostStatus& s) override {
      if (w_.options_.on_liveliness_lost) w_.options_.on_liveliness_lost(s);
    }
    void on_offered_incompatible_qos(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& s) override {
      report_error("writer on " + std::string(w_.info_.name) +
                   ": a reader requested incompatible QoS (policy id " +
                   std::to_string(s.last_policy_id) + "); this writer offers " + describe(w_.qos_));
    }

   private:
    Writer& w_;
  };

  bool fail(std::string_view why) {
    const std::uint64_t n = ++failures_;
    if (detail::should_report(n)) {
      report_error("publish on " + std::string(info_.name) + " failed: " + std::string(why) + " (" +
                   std::to_string(n) + " failure" + (n == 1 ? "" : "s") + ")");
    }
    return false;
  }

  std::shared_ptr<detail::ParticipantCore> core_;
  TopicInfo info_;
  QosSpec qos_;
  WriterOptions options_;
  Listener listener_;
  detail::MatchCounter matched_;
  std::atomic<std::uint64_t> failures_{0};
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;  // owned by the publisher
};

template <class Message>
struct ReaderOptions {
  QosOverrides qos;
  /// Set: the listener takes every sample and calls this (take() then finds nothing).
  std::function<void(const Message&, const eprosima::fastdds::dds::SampleInfo&)> on_sample;
  /// Samples without data: an instance disposed or left without writers (keyed topics).
  std::function<void(const eprosima::fastdds::dds::SampleInfo&)> on_instance_state;
  /// Set (and on_sample not): notification only; the caller take()s.
  std::function<void()> on_data_available;
  std::function<void(const eprosima::fastdds::dds::SubscriptionMatchedStatus&)> on_matched;
  std::function<void(const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&)>
      on_deadline_missed;
  std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)> on_liveliness_changed;
};

template <class PubSubT>
class Reader {
 public:
  using PubSubType = PubSubT;
  using Message = typename PubSubT::type;
  using Options = ReaderOptions<Message>;

  /// Throws DdsError with one line if the topic or the reader cannot be created.
  Reader(Participant& participant, const Topic<PubSubT>& topic, Options options = {})
      : core_(participant.core()),
        info_(topic.info),
        qos_(resolve_qos(topic.info.qos, options.qos)),
        options_(std::move(options)),
        listener_(*this) {
    namespace fdds = eprosima::fastdds::dds;
    fdds::Topic& t =
        core_->topic(info_, [] {
          return static_cast<fdds::TopicDataType*>(new detail::CheckedPubSubType<PubSubT>());
        });
    fdds::StatusMask mask = fdds::StatusMask::none();
    mask << fdds::StatusMask::subscription_matched()
         << fdds::StatusMask::requested_incompatible_qos()
         << fdds::StatusMask::requested_deadline_missed() << fdds::StatusMask::liveliness_changed();
    if (options_.on_sample || options_.on_data_available) {
      mask << fdds::StatusMask::data_available();
    }
    std::lock_guard lock(core_->mutex());
    reader_ = core_->subscriber().create_datareader(&t, reader_qos(qos_), &listener_, mask);
    if (reader_ == nullptr) {
      throw DdsError("create_datareader on " + std::string(info_.name) + " (" + describe(qos_) +
                     ") failed");
    }
  }

  ~Reader() {
    std::lock_guard lock(core_->mutex());
    if (core_->closed() || reader_ == nullptr) return;  // the participant deleted it already
    if (const ReturnCode rc = core_->subscriber().delete_datareader(reader_); !succeeded(rc)) {
      report_error("delete_datareader on " + std::string(info_.name) + " failed (" +
                   std::string(return_code_name(rc)) + ")");
    }
  }

  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes the next sample with data into `out` (its sequences keep their capacity, so steady
  /// state does not allocate). Samples without data are passed to on_instance_state and skipped.
  /// False when nothing is left.
  bool take(Message& out, eprosima::fastdds::dds::SampleInfo* info = nullptr) {
    if (core_->closed()) return false;
    return take_from(*reader_, out, info);
  }

  /// True when an unread sample is available, false after `timeout`.
  bool wait_for_data(std::chrono::nanoseconds timeout) {
    if (core_->closed()) return false;
    return reader_->wait_for_unread_message(detail::to_fastdds(timeout));
  }

  int matched_writers() const { return matched_.get(); }
  /// Samples of this topic refused in this process because they do not decode (a malformed
  /// boolean, a truncated payload): Fast DDS drops them; the reader goes on with the next.
  std::uint64_t undecodable_samples() const {
    return detail::CheckedPubSubType<PubSubT>::refused();
  }
  std::string last_undecodable_reason() const {
    return detail::CheckedPubSubType<PubSubT>::last_reason();
  }
  /// True once at least `count` writers are matched, false after `timeout`.
  bool wait_for_writers(int count, std::chrono::nanoseconds timeout) const {
    return matched_.wait_for(count, timeout);
  }

  const TopicInfo& topic() const { return info_; }
  const QosSpec& qos() const { return qos_; }
  eprosima::fastdds::dds::DataReader& native() { return *reader_; }

 private:
  class Listener : public eprosima::fastdds::dds::DataReaderListener {
   public:
    explicit Listener(Reader& r) : r_(r) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      if (r_.options_.on_sample) {
        // One scratch message per reader; Fast DDS may call from several threads.
        std::lock_guard lock(r_.scratch_mutex_);
        eprosima::fastdds::dds::SampleInfo info;
        while (r_.take_from(*reader, r_.scratch_, &info)) r_.options_.on_sample(r_.scratch_, info);
      } else if (r_.options_.on_data_available) {
        r_.options_.on_data_available();
      }
    }
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      r_.matched_.set(s.current_count);
      if (r_.options_.on_matched) r_.options_.on_matched(s);
    }
    void on_requested_deadline_missed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override {
      if (r_.options_.on_deadline_missed) r_.options_.on_deadline_missed(s);
    }
    void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::LivelinessChangedStatus& s) override {
      if (r_.options_.on_liveliness_changed) r_.options_.on_liveliness_changed(s);
    }
    void on_requested_incompatible_qos(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& s) override {
      report_error("reader on " + std::string(r_.info_.name) +
                   ": a writer offers incompatible QoS (policy id " +
                   std::to_string(s.last_policy_id) + "); this reader requests " +
                   describe(r_.qos_));
    }

   private:
    Reader& r_;
  };

  bool take_from(eprosima::fastdds::dds::DataReader& reader, Message& out,
                 eprosima::fastdds::dds::SampleInfo* info) {
    eprosima::fastdds::dds::SampleInfo local;
    eprosima::fastdds::dds::SampleInfo& si = info != nullptr ? *info : local;
    while (true) {
      const ReturnCode rc = reader.take_next_sample(&out, &si);
      report_undecodable();
      if (is_no_data(rc)) return false;
      if (!succeeded(rc)) {
        report_error("take on " + std::string(info_.name) + " failed (" +
                     std::string(return_code_name(rc)) + ")");
        return false;
      }
      if (si.valid_data) return true;
      if (options_.on_instance_state) options_.on_instance_state(si);
    }
  }

  // One line for the samples refused since the last report (the topic and the reason; Fast DDS
  // drops them before a SampleInfo names their writer).
  void report_undecodable() {
    const std::uint64_t now = undecodable_samples();
    const std::uint64_t before = reported_undecodable_.exchange(now);
    if (now <= before) return;
    report_error("refused " + std::to_string(now - before) + " undecodable sample(s) on " +
                 std::string(info_.name) + " (" + last_undecodable_reason() + "); " +
                 std::to_string(now) + " in all");
  }

  std::shared_ptr<detail::ParticipantCore> core_;
  TopicInfo info_;
  QosSpec qos_;
  Options options_;
  Listener listener_;
  detail::MatchCounter matched_;
  std::atomic<std::uint64_t> reported_undecodable_{detail::CheckedPubSubType<PubSubT>::refused()};
  std::mutex scratch_mutex_;
  Message scratch_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;  // owned by the subscriber
};

}  // namespace corvus::dds
