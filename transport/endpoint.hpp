// Typed DDS writer/reader over the fastddsgen types, with bounded waits.
#pragma once

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <map>
#include <mutex>
#include <vector>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <chrono>
#include <string>
#include <thread>

#include "core/runtime/clock.hpp"
#include "transport/participant.hpp"

namespace doblab::transport {

inline eprosima::fastrtps::Duration_t to_dds(std::chrono::nanoseconds d) {
  const auto ns = d.count() < 0 ? 0 : d.count();
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                        static_cast<uint32_t>(ns % 1000000000));
}

// Polls `count()` until it reaches n, the timeout passes or a stop signal came (false).
template <class F>
bool wait_until_count(F count, int n, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (count() < n) {
    if (std::chrono::steady_clock::now() >= end || stop_requested()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Loop and record topics live in the session's partition; the session topic in the default one;
// every_session: a reader in every session's partition (kEverySession), e.g. for all progress.
enum class Scope { session, default_partition, every_session };

// Which participants' readers a writer is matched with (from on_publication_matched; the DDS
// call for the list is unsupported in Fast DDS 2.9), so that "the monitor is subscribed" means
// the session's monitor, not any reader on the topic.
class MatchedReaders : public eprosima::fastdds::dds::DataWriterListener {
 public:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
    const GuidPrefix p = handle_prefix(info.last_subscription_handle);
    std::lock_guard<std::mutex> lock(m_);
    if (info.current_count_change > 0) ++count_[p];
    if (info.current_count_change < 0 && count_[p] > 0) --count_[p];
  }
  // True if a reader of every participant in `need` is matched.
  bool all_of(const std::vector<GuidPrefix>& need) const {
    std::lock_guard<std::mutex> lock(m_);
    for (const auto& p : need) {
      auto it = count_.find(p);
      if (it == count_.end() || it->second == 0) return false;
    }
    return true;
  }

 private:
  mutable std::mutex m_;
  std::map<GuidPrefix, int> count_;
};

template <class T, class PubSub>
class Writer {
 public:
  Writer(Participant& p, const char* topic, const eprosima::fastdds::dds::DataWriterQos& qos,
         Scope scope = Scope::session)
      : topic_(topic) {
    auto* pub = scope == Scope::session ? p.publisher() : p.session_publisher();
    writer_ = pub->create_datawriter(p.topic(topic, eprosima::fastdds::dds::TypeSupport(new PubSub())), qos,
                                     &matched_readers_, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (!writer_ && p.security()) throw p.denied(topic, "publishing", scope == Scope::session);
    if (!writer_) throw TransportError(std::string("cannot create DDS writer on ") + topic);
  }
  bool write(T& sample) { return writer_->write(&sample); }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  bool wait_for_match(int n, std::chrono::milliseconds timeout) const {
    return wait_until_count([this] { return matched(); }, n, timeout);
  }
  bool wait_acknowledged(std::chrono::milliseconds timeout) {
    return writer_->wait_for_acknowledgments(to_dds(timeout)) == ReturnCode_t::RETCODE_OK;
  }
  const std::string& topic_name() const { return topic_; }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }
  // A reader of each of these participants is matched.
  bool matched_with(const std::vector<GuidPrefix>& participants) const { return matched_readers_.all_of(participants); }
  ~Writer() {
    if (writer_) writer_->set_listener(nullptr);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

 private:
  std::string topic_;
  MatchedReaders matched_readers_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

template <class T, class PubSub>
class Reader {
 public:
  Reader(Participant& p, const char* topic, const eprosima::fastdds::dds::DataReaderQos& qos,
         eprosima::fastdds::dds::DataReaderListener* listener = nullptr, Scope scope = Scope::session)
      : topic_(topic) {
    using eprosima::fastdds::dds::StatusMask;
    auto* sub = scope == Scope::session             ? p.subscriber()
                : scope == Scope::default_partition ? p.session_subscriber()
                                                    : p.every_session_subscriber();
    reader_ = sub->create_datareader(p.topic(topic, eprosima::fastdds::dds::TypeSupport(new PubSub())),
                                                qos, listener,
                                                listener ? StatusMask::data_available() : StatusMask::none());
    if (!reader_ && p.security()) throw p.denied(topic, "subscribing", scope != Scope::default_partition);
    if (!reader_) throw TransportError(std::string("cannot create DDS reader on ") + topic);
    reader_->get_statuscondition().set_enabled_statuses(StatusMask::data_available());
    waitset_.attach_condition(reader_->get_statuscondition());
  }
  // Next valid sample, if any (skips dispose/unregister notifications).
  bool take(T& out, eprosima::fastdds::dds::SampleInfo& info) {
    while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }
  bool take(T& out) {
    eprosima::fastdds::dds::SampleInfo info;
    return take(out, info);
  }
  // Blocks until data may be available or the timeout passes.
  bool wait(std::chrono::nanoseconds timeout) {
    eprosima::fastdds::dds::ConditionSeq active;
    return waitset_.wait(active, to_dds(timeout)) == ReturnCode_t::RETCODE_OK;
  }
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  bool wait_for_match(int n, std::chrono::milliseconds timeout) const {
    return wait_until_count([this] { return matched(); }, n, timeout);
  }
  const std::string& topic_name() const { return topic_; }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

 private:
  std::string topic_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::WaitSet waitset_;
};

}  // namespace doblab::transport
