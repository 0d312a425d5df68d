// A pty pair standing in for a USB serial adapter, plus the stable by-id-style symlink to it.
// plug() opens a fresh pair and points the link at the slave; unplug() closes the master (the
// slave side then reads EIO, as after a real unplug) and removes the link, as udev would.
#pragma once

#include <string>

namespace fieldtrack::drivers {

class PtyLink {
 public:
  /// \brief \p dir "" creates (and later removes) a private temp directory.
  PtyLink(std::string dir, const std::string& name);
  ~PtyLink();
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  void plug();  // throws std::runtime_error if no pty can be had
  void unplug();
  bool plugged() const { return master_ >= 0; }
  int master() const { return master_; }
  const std::string& link_path() const { return link_path_; }
  const std::string& slave_path() const { return slave_path_; }

 private:
  std::string dir_;
  bool own_dir_ = false;
  std::string link_path_;
  std::string slave_path_;
  int master_ = -1;
  int slave_ = -1;  // held open so the master never sees a hang-up while the driver reconnects
};

}  // namespace fieldtrack::drivers
