#pragma once

// The component API: a component is a class with a static declare(Spec&) and
// the lifecycle configure -> start -> process* -> stop, registered in its
// shared library by TIPFLOW_COMPONENT. It sees the rest of the graph only
// through its Context: the messages on its ports, the clock and the log.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "tipflow/framework/messages.hpp"
#include "tipflow/framework/params.hpp"
#include "tipflow/framework/spec.hpp"
#include "tipflow/framework/version.hpp"

namespace tipflow {

// A type-erased, immutable, shared message: copying an AnyMessage never
// copies the payload.
struct AnyMessage {
  std::shared_ptr<const void> ptr;
  std::string_view type;  // MessageTraits<T>::name; static storage
  std::int64_t stamp_ns = 0;

  explicit operator bool() const { return static_cast<bool>(ptr); }
};

template <Message T>
AnyMessage make_any(std::shared_ptr<const T> m) {
  const std::int64_t stamp = m ? stamp_ns(*m) : 0;
  return AnyMessage{std::move(m), MessageTraits<T>::name, stamp};
}

// A message being filled for one output, type-erased (see Loaned<T>).
// `sample` is the storage: the transport's loaned buffer when `finish` is
// set, else the heap message `heap` owns. finish(true) publishes the
// loaned buffer, finish(false) gives it back unpublished.
struct LoanAny {
  void* sample = nullptr;
  std::shared_ptr<void> heap;
  std::function<void(bool publish)> finish;
  const void* origin = nullptr;  // the executor's: which output lent it
};

// A message to fill in place and publish once, from Context::loan<T>().
// When the output's only readers are in other processes of this host and T
// is a plain (fixed-size) type, it lives in the DDS writer's shared memory
// and publishing it copies nothing; otherwise it is an ordinary message on
// the heap and publishing shares it as publish(port, shared_ptr) does.
// Either way set every field you mean to send: a loaned buffer holds
// whatever an earlier message left in it (for msg::Image, the header is
// cleared and only the pixel bytes past data_size are left unspecified).
// Move-only; one not published is given back when it goes out of scope.
// Publish or drop it in the activation that asked for it: a transport's
// buffer belongs to a writer that does not outlive the run.
template <Message T>
class Loaned {
 public:
  Loaned(Loaned&& o) noexcept : a_(std::move(o.a_)) { o.a_ = {}; }
  Loaned& operator=(Loaned&& o) noexcept {
    if (this != &o) {
      give_back();
      a_ = std::move(o.a_);
      o.a_ = {};
    }
    return *this;
  }
  Loaned(const Loaned&) = delete;
  Loaned& operator=(const Loaned&) = delete;
  ~Loaned() { give_back(); }

  T& operator*() const { return *get(); }
  T* operator->() const { return get(); }
  T* get() const { return static_cast<T*>(a_.sample); }
  // True when publishing hands the transport this buffer without a copy.
  bool zero_copy() const { return static_cast<bool>(a_.finish); }

 private:
  friend class Context;
  explicit Loaned(LoanAny a) : a_(std::move(a)) {}
  void give_back() {
    if (a_.finish) a_.finish(false);
    a_ = {};
  }
  LoanAny a_;
};

class Context {
 public:
  virtual ~Context() = default;

  // The message that ran this activation on `port`, or for a latched or
  // not-fired port the latest one received; nullptr if none yet.
  template <Message T>
  std::shared_ptr<const T> input(std::string_view port) const {
    const AnyMessage& m = input_any(port);
    if (m && m.type != MessageTraits<T>::name) type_error(port, MessageTraits<T>::name, m.type);
    return std::static_pointer_cast<const T>(m.ptr);
  }
  // True if this activation was caused by a message on `port` (or by its
  // sync group).
  virtual bool fired(std::string_view port) const = 0;
  // True if this activation was caused by the component's timer.
  virtual bool timer_fired() const = 0;
  // True if some component listens on (or writes) this port.
  virtual bool connected(std::string_view port) const = 0;

  template <Message T>
  void publish(std::string_view port, std::shared_ptr<const T> m) {
    publish_any(port, make_any<T>(std::move(m)));
  }
  template <Message T>
  void publish(std::string_view port, T&& value) {
    publish<T>(port, std::make_shared<const T>(std::forward<T>(value)));
  }
  // A message to fill and then publish on `port` (see Loaned): for large
  // plain messages (images) whose readers are other processes of this host,
  // it saves copying the payload into the transport.
  template <Message T>
  Loaned<T> loan(std::string_view port) {
    LoanAny a = loan_any(port, MessageTraits<T>::name);
    if (!a.sample) {
      auto m = std::make_shared<T>();
      a.sample = m.get();
      a.heap = std::move(m);
    }
    return Loaned<T>(std::move(a));
  }
  // Publishes a loaned message; `m` is spent (empty) afterwards.
  template <Message T>
  void publish(std::string_view port, Loaned<T>&& m) {
    LoanAny a = std::move(m.a_);
    m.a_ = {};
    if (a.finish) publish_loan(port, std::move(a));
    else if (a.heap) publish<T>(port, std::static_pointer_cast<const T>(a.heap));
    else empty_loan_error(port);
  }

  // The graph clock: simulated in deterministic mode, else steady time
  // since the graph started.
  virtual std::int64_t now_ns() const = 0;
  double now() const { return to_seconds(now_ns()); }
  virtual bool deterministic() const = 0;

  // A source has nothing more to produce: its timer stops. When every
  // source has ended and all messages are processed, the graph finishes.
  virtual void end_of_stream() = 0;
  // Ends the whole run (a behaviour that completed its experiment).
  virtual void request_stop(std::string reason, int exit_code = 0) = 0;

  virtual const std::string& name() const = 0;
  virtual void info(std::string_view text) = 0;
  virtual void warn(std::string_view text) = 0;

 protected:
  virtual const AnyMessage& input_any(std::string_view port) const = 0;
  virtual void publish_any(std::string_view port, AnyMessage m) = 0;
  // The transport's buffer for a message of `type` on `port`, or an empty
  // LoanAny when it has none for it (the message then goes on the heap).
  virtual LoanAny loan_any(std::string_view port, std::string_view type) {
    (void)port, (void)type;
    return {};
  }
  // Publishes a buffer from loan_any (its `finish` set).
  virtual void publish_loan(std::string_view port, LoanAny a) {
    (void)port;
    a.finish(true);
  }
  [[noreturn]] void type_error(std::string_view port, std::string_view want, std::string_view got) const;
  [[noreturn]] void empty_loan_error(std::string_view port) const;
};

class Component {
 public:
  virtual ~Component() = default;
  // Reads parameters; may throw to refuse them (the message names the
  // component). Called once, before start().
  virtual void configure(const Params& params, Context& ctx) { (void)params; (void)ctx; }
  virtual void start(Context& ctx) { (void)ctx; }
  // One activation: a message (or a paired set) arrived, or the timer fired.
  virtual void process(Context& ctx) = 0;
  virtual void stop(Context& ctx) { (void)ctx; }
};

namespace detail {

// The C-compatible record a plugin hands to the runtime at load time. Its
// first two fields never change, so the runtime can refuse a plugin built
// against another framework before touching anything else.
struct ComponentRegistration {
  int abi_version;
  const char* framework_version;
  const char* type_name;
  const char* source_file;
  void (*declare)(Spec&);
  Component* (*create)();
  void (*destroy)(Component*);
};

}  // namespace detail
}  // namespace tipflow

extern "C" void tipflow_register_component_v1(const tipflow::detail::ComponentRegistration* reg);

namespace tipflow::detail {

template <class C>
struct Registrar {
  explicit Registrar(const char* type_name, const char* file) {
    static const ComponentRegistration reg{
        TIPFLOW_ABI_VERSION,
        TIPFLOW_FRAMEWORK_VERSION,
        type_name,
        file,
        [](Spec& s) { C::declare(s); },
        []() -> Component* { return new C(); },
        [](Component* c) { delete c; }};
    tipflow_register_component_v1(&reg);
  }
};

}  // namespace tipflow::detail

#define TIPFLOW_DETAIL_CAT2(a, b) a##b
#define TIPFLOW_DETAIL_CAT(a, b) TIPFLOW_DETAIL_CAT2(a, b)

// Registers `Class` (which must have `static void declare(tipflow::Spec&)`)
// under the graph type name `type_name`. Use once per component, in its .cpp.
#define TIPFLOW_COMPONENT(Class, type_name)                                          \
  namespace {                                                                        \
  const ::tipflow::detail::Registrar<Class> TIPFLOW_DETAIL_CAT(tipflow_registrar_, __LINE__){ \
      type_name, __FILE__};                                                          \
  }
