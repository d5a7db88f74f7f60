// doblab runs: the sessions alive on a DDS domain, from their doblab/session announcements
// (transient-local, so a late reader gets each plant's latest), their plants' doblab/progress
// (in the sessions' partitions) and the peer tags of the participants that joined them.
#include <cstdio>
#include <iostream>
#include <map>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "core/base/utf8.hpp"
#include "core/base/number_text.hpp"
#include "session/session_link.hpp"

namespace doblab::cli {

namespace {
const char* kRunsHelp =
    "usage: doblab runs [--domain N] [--profile loopback|FILE] [--wait S] [--pki DIR]\n"
    "\n"
    "Lists the doblab sessions alive on DDS domain N (default 0): name, run id, mode, progress k\n"
    "of the samples, the plant's host and the nodes that joined. Listens for S s (default 1.5).\n"
    "With --pki DIR (scripts/make-pki.sh) it joins a DDS Security domain as the launcher role;\n"
    "without it, sessions of secure runs are invisible.\n";
}

int cmd_runs(const Args& args) {
  Scenario s;
  double wait = 1.5;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kRunsHelp;
      return 0;
    }
    if (i + 1 >= args.size()) throw UsageError(a + ": expected a value or unknown argument");
    const std::string v = args[++i];
    if (a == "--domain") {
      // digits only, as network.domain in a scenario (1.8e2 or 180.0 is no domain id)
      const bool digits = !v.empty() && v.size() <= 3 && v.find_first_not_of("0123456789") == std::string::npos;
      const auto d = digits ? parse_finite_number(v) : std::nullopt;
      if (!d || *d > 232) throw UsageError("--domain: expected a whole number 0..232, got '" + printable(v) + "'");
      s.network.domain = static_cast<int>(*d);
    } else if (a == "--profile") {
      s.network.profile = v;
    } else if (a == "--pki") {
      s.network.security = SecurityParams{true, v};
    } else if (a == "--wait") {
      const auto w = parse_finite_number(v);
      if (!w || *w <= 0 || *w > 60) throw UsageError("--wait: expected seconds in (0, 60], got '" + v + "'");
      wait = *w;
    } else {
      throw UsageError("unknown argument '" + a + "'");
    }
  }
  // Its subscriber in every session's partition: the progress k is on doblab/progress there.
  transport::Participant p(s.network.domain, s.network.profile, "doblab-runs",
                           runtime::encode_tag({"tool", 0xffffffffffffffffULL, ""}), transport::kEverySession,
                           transport::credentials(s.network.security, "launcher", s.network.domain));
  const auto sessions =
      transport::read_sessions(p, std::chrono::milliseconds(static_cast<long>(wait * 1000)), /*with_progress=*/true);
  const auto peers = p.peers().snapshot();
  std::printf("%-24s %-16s %-9s %-21s %-16s %s\n", "NAME", "RUN ID", "MODE", "K / SAMPLES", "PLANT HOST", "NODES");
  for (const auto& x : sessions) {
    std::string nodes;
    for (const auto& peer : peers) {
      if (peer.alive && peer.tag && peer.tag->run_id == x.run_id()) nodes += (nodes.empty() ? "" : ",") + peer.tag->role;
    }
    char k[64];
    std::snprintf(k, sizeof k, "%lld/%lld", static_cast<long long>(x.k()), static_cast<long long>(x.samples()));
    std::printf("%-24s %-16s %-9s %-21s %-16s %s\n", x.name().c_str(), runtime::run_id_text(x.run_id()).c_str(),
                x.mode().c_str(), k, x.host().c_str(), nodes.c_str());
  }
  if (sessions.empty()) std::printf("(no live session on domain %d)\n", s.network.domain);
  return 0;
}

}  // namespace doblab::cli
