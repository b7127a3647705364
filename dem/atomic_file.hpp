// Result files are written to a temporary name beside the target and renamed into
// place when complete (rename(2) is atomic on POSIX), so a crash or an error never
// leaves a half-written result behind.
#pragma once
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace bg::dem {

inline std::string temporary_name(const std::string& path) {
  return path + ".part" + std::to_string(static_cast<long>(::getpid()));
}

/// Moves a finished temporary file into place; throws on failure.
inline void commit_file(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot move " + tmp + " to " + path);
  }
}

/// An output stream that becomes `path` only when commit() is called; destroyed
/// uncommitted (e.g. by an exception) it removes its temporary file.
class AtomicOfstream {
 public:
  explicit AtomicOfstream(const std::string& path)
      : path_(path), tmp_(temporary_name(path)), out_(tmp_) {
    if (!out_) throw std::runtime_error("cannot open " + tmp_ + " for writing");
    out_.precision(10);
  }
  ~AtomicOfstream() {
    if (!done_) {
      out_.close();
      std::remove(tmp_.c_str());
    }
  }
  AtomicOfstream(const AtomicOfstream&) = delete;
  AtomicOfstream& operator=(const AtomicOfstream&) = delete;
  std::ofstream& stream() { return out_; }
  template <class T>
  AtomicOfstream& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  void commit() {
    out_.close();
    if (!out_) throw std::runtime_error("error writing " + tmp_);
    commit_file(tmp_, path_);
    done_ = true;
  }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool done_ = false;
};

}  // namespace bg::dem
