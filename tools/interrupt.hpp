// Safe interruption: on SIGINT or SIGTERM the CLI deletes the temporary files of any write in
// progress (io/atomic_file), prints one line and exits 128 + the signal (130, 143), so Ctrl-C or
// a job scheduler's kill leaves neither a partial output nor a hidden temporary behind.
#pragma once

namespace ivmesh::cli {

// Installs the handlers (SIGINT only when it is not ignored, as under nohup or `cmd &` in a script).
void install_interrupt_handlers();
// Whether a progress line is open on the terminal (tools/progress_printer.cpp): the handler ends it
// before its own line.
void set_stderr_line_open(bool open);

}  // namespace ivmesh::cli
