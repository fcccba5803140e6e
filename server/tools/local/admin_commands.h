// The `hitchhike admin` subcommands: API key management on a data directory.
// Same exit-code rules as commands.h: 0 success, 2 bad input (one "error: ..." line on stderr),
// 1 internal failure (e.g. an unreadable keys database).
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_ADMIN_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_ADMIN_COMMANDS_H_

#include <string>

namespace hh::cli {

struct AdminCreateKeyArgs {
  std::string data_dir;
  std::string operator_id;
  bool admin = false;
};
// `hitchhike admin create-key --data-dir DIR --operator OP [--admin]`: opens DIR/keys.sqlite
// (creating DIR and the database if needed; safe while a server has it open), creates a key and
// prints the plaintext key alone on stdout followed by a newline. The key is not stored and
// cannot be shown again.
int RunAdminCreateKey(const AdminCreateKeyArgs& a);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_ADMIN_COMMANDS_H_
