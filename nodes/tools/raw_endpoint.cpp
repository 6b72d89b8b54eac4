#include "nodes/tools/raw_endpoint.hpp"

#include <cstring>
#include <exception>
#include <utility>

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "nodes/dds/status.hpp"

namespace corvus::tools {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

// A payload holding a copy of `bytes` (SerializedPayload_t frees its buffer itself).
void fill_payload(const std::vector<std::uint8_t>& bytes, SerializedPayload_t& payload) {
  payload.reserve(static_cast<std::uint32_t>(bytes.size()));
  if (!bytes.empty()) std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  payload.encapsulation = bytes.size() >= 2 && bytes[1] == 0 ? CDR_BE : CDR_LE;
}

template <class PubSubT>
class RawType final : public fdds::TopicDataType {
 public:
  RawType() {
    setName(real_.getName());
    m_typeSize = real_.m_typeSize;
    m_isGetKeyDefined = real_.m_isGetKeyDefined;
  }

  bool serialize(void* data, SerializedPayload_t* payload) override {
    const std::vector<std::uint8_t>& b = static_cast<RawMessage*>(data)->bytes;
    // At least the encapsulation header, and no more than the payload holds.
    if (b.size() < 4 || b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<std::uint32_t>(b.size());
    payload->encapsulation = b[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }

  bool deserialize(SerializedPayload_t* payload, void* data) override {
    std::vector<std::uint8_t>& b = static_cast<RawMessage*>(data)->bytes;
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<std::uint32_t>(static_cast<RawMessage*>(data)->bytes.size());
    return [n] { return n; };
  }

  void* createData() override { return new RawMessage(); }
  void deleteData(void* data) override { delete static_cast<RawMessage*>(data); }

  // Keyed topics only: the generated code decodes the payload and computes the key.
  bool getKey(void* data, InstanceHandle_t* handle, bool force_md5) override {
    if (!m_isGetKeyDefined) return false;
    SerializedPayload_t payload;
    fill_payload(static_cast<RawMessage*>(data)->bytes, payload);
    std::lock_guard lock(mutex_);
    try {
      if (!real_.deserialize(&payload, &sample_)) return false;
    } catch (const std::exception&) {
      return false;
    }
    return real_.getKey(&sample_, handle, force_md5);
  }

 private:
  PubSubT real_;
  std::mutex mutex_;
  typename PubSubT::type sample_;
};

template <class PubSubT>
fdds::TopicDataType* make_raw_type() {
  return new RawType<PubSubT>();
}

template <class PubSubT>
Value decode(const std::vector<std::uint8_t>& bytes) {
  PubSubT type;
  typename PubSubT::type message;
  SerializedPayload_t payload;
  fill_payload(bytes, payload);
  bool ok = false;
  try {
    ok = type.deserialize(&payload, &message);
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) {
    throw ToolError("a " + ros_type_name(type.getName()) + " payload of " +
                    std::to_string(bytes.size()) + " bytes does not decode");
  }
  // The generated deserializer stops where the message ends: a longer payload than the type can
  // hold is not one of its samples (a writer could not have sent it).
  if (bytes.size() > type.m_typeSize) {
    throw ToolError("a " + ros_type_name(type.getName()) + " payload of " +
                    std::to_string(bytes.size()) + " bytes is longer than the type's " +
                    std::to_string(type.m_typeSize) + "-byte maximum");
  }
  return to_value(message);
}

template <class PubSubT>
Value schema() {
  return to_value(typename PubSubT::type{});
}

template <class PubSubT>
std::vector<std::uint8_t> serialize_default() {
  PubSubT type;
  typename PubSubT::type message;
  SerializedPayload_t payload(type.m_typeSize);
  if (!type.serialize(&message, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

}  // namespace

const std::vector<MessageType>& message_types() {
  static const std::vector<MessageType> types = [] {
    std::vector<MessageType> out;
    dds::for_each_topic([&out]<class PubSubT>(const dds::Topic<PubSubT>& t) {
      out.push_back(MessageType{dds::find_topic(t.info.name), &make_raw_type<PubSubT>,
                                &decode<PubSubT>, &schema<PubSubT>, &serialize_default<PubSubT>});
    });
    return out;
  }();
  return types;
}

const MessageType* find_message_type(std::string_view topic_name) {
  for (const MessageType& t : message_types()) {
    if (t.topic->name == topic_name || t.topic->wire_name == topic_name) return &t;
  }
  return nullptr;
}

const MessageType& require_message_type(std::string_view topic_name) {
  if (const MessageType* t = find_message_type(topic_name)) return *t;
  std::string known;
  for (const MessageType& t : message_types()) {
    known += (known.empty() ? "" : ", ") + std::string(t.topic->name);
  }
  throw ArgumentError("unknown topic '" + std::string(topic_name) + "' (corvus topics: " + known +
                      ")");
}

std::string ros_type_name(std::string_view name) {
  // a::b::dds_::T_ -> a/b/T
  const std::string_view marker = "::dds_::";
  const std::size_t m = name.rfind(marker);
  if (m == std::string_view::npos || name.size() < m + marker.size() + 2 || name.back() != '_') {
    return std::string(name);
  }
  std::string out;
  const std::string_view ns = name.substr(0, m);
  for (std::size_t i = 0; i < ns.size(); ++i) {
    if (ns.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += ns[i];
    }
  }
  const std::string_view type = name.substr(m + marker.size());
  return out + "/" + std::string(type.substr(0, type.size() - 1));
}

// ---- RawReader ----------------------------------------------------------------------------------

RawReader::RawReader(dds::Participant& participant, const MessageType& type,
                     const dds::QosSpec& qos, Callback on_sample)
    : core_(participant.core()),
      type_(type),
      qos_(qos),
      on_sample_(std::move(on_sample)),
      listener_(*this) {
  fdds::Topic* topic = nullptr;
  try {
    topic = &core_->topic(*type_.topic, type_.make_raw_type);
  } catch (const dds::DdsError& e) {
    throw ToolError(e.what());
  }
  fdds::StatusMask mask = fdds::StatusMask::none();
  mask << fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched();
  std::lock_guard lock(core_->mutex());
  reader_ = core_->subscriber().create_datareader(topic, dds::reader_qos(qos_), &listener_, mask);
  if (reader_ == nullptr) {
    throw ToolError("create_datareader on " + std::string(type_.topic->name) + " (" +
                    dds::describe(qos_) + ") failed");
  }
}

RawReader::~RawReader() {
  std::lock_guard lock(core_->mutex());
  if (core_->closed() || reader_ == nullptr) return;
  if (const dds::ReturnCode rc = core_->subscriber().delete_datareader(reader_);
      !dds::succeeded(rc)) {
    dds::report_error("delete_datareader on " + std::string(type_.topic->name) + " failed (" +
                      std::string(dds::return_code_name(rc)) + ")");
  }
}

int RawReader::matched_writers() const {
  std::lock_guard lock(mutex_);
  return matched_;
}

void RawReader::Listener::on_data_available(fdds::DataReader* reader) {
  std::lock_guard lock(r_.mutex_);
  fdds::SampleInfo info;
  while (true) {
    const dds::ReturnCode rc = reader->take_next_sample(&r_.scratch_, &info);
    if (dds::is_no_data(rc)) return;
    if (!dds::succeeded(rc)) {
      dds::report_error("take on " + std::string(r_.type_.topic->name) + " failed (" +
                        std::string(dds::return_code_name(rc)) + ")");
      return;
    }
    if (!info.valid_data) continue;
    RawSample s;
    s.bytes = std::move(r_.scratch_.bytes);
    r_.scratch_.bytes = {};
    s.reception_ns = info.reception_timestamp.to_ns();
    s.source_ns = info.source_timestamp.to_ns();
    r_.on_sample_(std::move(s));
  }
}

void RawReader::Listener::on_subscription_matched(fdds::DataReader*,
                                                  const fdds::SubscriptionMatchedStatus& s) {
  std::lock_guard lock(r_.mutex_);
  r_.matched_ = s.current_count;
}

// ---- RawWriter ----------------------------------------------------------------------------------

RawWriter::RawWriter(dds::Participant& participant, const MessageType& type,
                     const dds::QosSpec& qos)
    : core_(participant.core()), type_(type), qos_(qos), listener_(*this) {
  fdds::Topic* topic = nullptr;
  try {
    topic = &core_->topic(*type_.topic, type_.make_raw_type);
  } catch (const dds::DdsError& e) {
    throw ToolError(e.what());
  }
  fdds::StatusMask mask = fdds::StatusMask::none();
  mask << fdds::StatusMask::publication_matched();
  std::lock_guard lock(core_->mutex());
  writer_ = core_->publisher().create_datawriter(topic, dds::writer_qos(qos_), &listener_, mask);
  if (writer_ == nullptr) {
    throw ToolError("create_datawriter on " + std::string(type_.topic->name) + " (" +
                    dds::describe(qos_) + ") failed");
  }
}

RawWriter::~RawWriter() {
  std::lock_guard lock(core_->mutex());
  if (core_->closed() || writer_ == nullptr) return;
  if (const dds::ReturnCode rc = core_->publisher().delete_datawriter(writer_);
      !dds::succeeded(rc)) {
    dds::report_error("delete_datawriter on " + std::string(type_.topic->name) + " failed (" +
                      std::string(dds::return_code_name(rc)) + ")");
  }
}

bool RawWriter::publish(const std::vector<std::uint8_t>& bytes) {
  if (core_->closed()) return false;
  scratch_.bytes = bytes;
  dds::ReturnCode rc;
  try {
    rc = writer_->write(&scratch_, fdds::HANDLE_NIL);
  } catch (const std::exception& e) {
    dds::report_error("publish on " + std::string(type_.topic->name) + " failed: " + e.what());
    return false;
  }
  return dds::succeeded(rc);
}

int RawWriter::matched_readers() const {
  std::lock_guard lock(mutex_);
  return matched_;
}

bool RawWriter::wait_for_readers(int count, std::chrono::nanoseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

bool RawWriter::wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
  if (core_->closed()) return false;
  const auto secs = timeout.count() / 1'000'000'000;
  const auto nsecs = timeout.count() % 1'000'000'000;
  return dds::succeeded(writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
      static_cast<std::int32_t>(secs), static_cast<std::uint32_t>(nsecs))));
}

void RawWriter::Listener::on_publication_matched(fdds::DataWriter*,
                                                 const fdds::PublicationMatchedStatus& s) {
  {
    std::lock_guard lock(w_.mutex_);
    w_.matched_ = s.current_count;
  }
  w_.cv_.notify_all();
}

}  // namespace corvus::tools
