#pragma once
// The output folder of a command: made, proven writable, locked against a second roughgas for
// the whole command, checked against the command's inputs and against an earlier run in it.
//
// Lock: flock(2) on DIR/.roughgas.lock, which holds "pid P: COMMAND" of the holder and is
// removed when the holder releases it (a holder that was killed leaves it unlocked: the next
// command takes it). A folder in use is refused with one line naming the holder (exit 2).
#include <string>
#include <vector>

#include "app/cli.hpp"

namespace roughgas::app {

struct ClaimOptions {
  // Files the command reads. None of them may be a file the command writes or removes in DIR
  // (compared by filesystem identity); each is also protected against every later write.
  std::vector<std::string> inputs;
  // The --resume folder: a run found in DIR is this run's own when DIR is that folder.
  std::string resume;
  // Refuse a DIR that holds files of another run unless --replace (then remove them first).
  bool check_previous = true;
  bool replace = false;
  // Entries this command rewrites whatever it finds (theory.csv, theory.json of `theory
  // --vary`: cheap to make again, and asked for): a folder holding only these is no other run.
  std::vector<std::string> own_files;
  // The holder named in the lock: the command as invoked (argv); empty: "roughgas".
  std::vector<std::string> holder;
  bool paper = false;  // `paper`: its scenes/ and fdr/ are its own entries too
  bool merge = false;  // `merge`: DIR/partial holds its input shards (never written or removed)
};

class OutputFolder {
 public:
  OutputFolder() = default;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  OutputFolder(OutputFolder&& o) noexcept;
  OutputFolder& operator=(OutputFolder&& o) noexcept;
  ~OutputFolder();

  // Unlocks (removing the lock file). Idempotent.
  void release();
  // release(), then removes DIR when this claim created it and it is empty (bad input).
  void abandon();
  bool created() const { return created_; }

 private:
  friend OutputFolder claim_output_folder(const std::string&, const ClaimOptions&);
  std::string dir_;
  int fd_ = -1;
  bool created_ = false;
};

// Creates DIR, proves it writable, locks it and checks it (ClaimOptions). Throws InputError
// (leaving nothing behind that it made) when any step refuses.
OutputFolder claim_output_folder(const std::string& dir, const ClaimOptions& options);
// The same for a command line: holder its argv, paper and merge from its command.
OutputFolder claim_output_folder(const std::string& dir, const CommandLine& cl,
                                 ClaimOptions options);

// True for an entry roughgas writes in an output folder (known names, fig*, point-*, level-*,
// knob-*, collapse-replica-*, their temporaries, and a folder whose name holds '=': a sweep
// point); `paper` adds the paper's scenes/ and fdr/.
bool roughgas_entry(const std::string& name, bool paper, bool is_directory = false);

// The folders of a sweep's points (each a list of "KEY=VALUE"), named by their values:
// "r=0.1", "f_dr=10,T_dr=10". A key is shortened to its last part unless two varied keys share
// it; characters other than [A-Za-z0-9._+-] become '_'; a name that would repeat gets "-K"
// (K the point's index) appended, so every point has its own folder.
std::vector<std::string> point_directories(const std::vector<std::vector<std::string>>& points);

// A scene name as a folder name: only [A-Za-z0-9._-] (others become '_'), no leading dots,
// never empty ("scene").
std::string safe_stem(const std::string& name);

// The command line as a POSIX shell would need it (each word quoted where needed).
std::string shell_words(const std::vector<std::string>& words);

}  // namespace roughgas::app
