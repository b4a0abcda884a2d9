// The serial link to the board in Python: open_serial_link() and the ServoLink it returns
// (move, move_to, status, limits, wait_until_settled). Every call that talks to the board runs without
// the GIL; a failure raises DeviceError with the library's message.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/number_format.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {

void bind_device(py::module_& m) {
  using device::ServoLimits;
  using device::ServoStatus;
  py::class_<ServoStatus>(m, "ServoStatus", "The board's report (S): where the pulses are and where they are going.")
      .def_readonly("pan_us", &ServoStatus::pan_us, "The pan pulse now (us); it slews toward target_pan_us.")
      .def_readonly("tilt_us", &ServoStatus::tilt_us)
      .def_readonly("target_pan_us", &ServoStatus::target_pan_us)
      .def_readonly("target_tilt_us", &ServoStatus::target_tilt_us)
      .def_readonly("settled", &ServoStatus::settled, "Both pulses reached their targets.")
      .def_readonly("attached", &ServoStatus::attached, "The pulses are output (false after detach).")
      .def("__repr__", [](const ServoStatus& s) {
        return "ServoStatus(pan_us=" + io::shortest_decimal(s.pan_us) + ", tilt_us=" + io::shortest_decimal(s.tilt_us) +
               ", settled=" + (s.settled ? "True" : "False") + ")";
      });
  py::class_<ServoLimits>(m, "ServoLimits", "The pulse limits the firmware enforces (its EEPROM), us.")
      .def_readonly("pan_min_us", &ServoLimits::pan_min_us)
      .def_readonly("pan_max_us", &ServoLimits::pan_max_us)
      .def_readonly("tilt_min_us", &ServoLimits::tilt_min_us)
      .def_readonly("tilt_max_us", &ServoLimits::tilt_max_us);
  py::class_<device::ApproachedMove>(m, "ApproachedMove",
                                     "ServoLink.move_to()'s move: the take-up pose's status when one was needed, the\n"
                                     "final one, and warnings (a take-up cut short by a lower limit).")
      .def_property_readonly("take_up", [](const device::ApproachedMove& a) { return a.take_up; },
                             "The ServoStatus where the take-up pose settled, or None when the move came from below.")
      .def_readonly("settled", &device::ApproachedMove::settled, "The ServoStatus where the final pose settled.")
      .def_property_readonly("pan_us", [](const device::ApproachedMove& a) { return a.approach.pan.pulse_us; },
                             "The final pan pulse commanded (on the firmware's step).")
      .def_property_readonly("tilt_us", [](const device::ApproachedMove& a) { return a.approach.tilt.pulse_us; })
      .def_property_readonly("warnings", &device::ApproachedMove::warnings)
      .def("__repr__", [](const device::ApproachedMove& a) {
        std::string text = "ApproachedMove(pan_us=" + io::shortest_decimal(a.approach.pan.pulse_us) +
                           ", tilt_us=" + io::shortest_decimal(a.approach.tilt.pulse_us) + ", take_up=";
        text += a.take_up ? "(" + io::shortest_decimal(a.take_up->pan_us) + ", " + io::shortest_decimal(a.take_up->tilt_us) + ")"
                          : std::string("None");
        return text + ")";
      });
  py::class_<SerialLinkHolder>(m, "ServoLink",
                     "The link to the pantilt firmware (docs/protocol.md): checksummed commands, resends on a\n"
                     "lost or corrupted reply. Open with open_serial_link(); close with close() or `with`.")
      .def("move", [](SerialLinkHolder& h, double pan, double tilt) { h.get().move(pan, tilt); }, "pan_us"_a, "tilt_us"_a,
           py::call_guard<py::gil_scoped_release>(),
           "Commands both servos (rounded to the firmware's 0.5 us step); raises DeviceError when the\n"
           "board refuses (outside its limits) or does not answer.")
      .def(
          "move_to",
          [](SerialLinkHolder& h, const PanTiltModel& model, double pan_us, double tilt_us, double settle_timeout_s) {
            device::ServoLink& link = h.get();
            return device::move_approaching(link, device::within_board_limits(model, link.limits()), pan_us, tilt_us,
                                            settle_timeout_s);
          },
          "model"_a, "pan_us"_a, "tilt_us"_a, "settle_timeout_s"_a = 5.0, py::call_guard<py::gil_scoped_release>(),
          "Moves to aim()'s pulses as pt_aim --device does: each servo arrives from below, as the\n"
          "calibrated maps assume, through a take-up pose first when the board's last targets are above\n"
          "(the model's backlash; within its limits and the board's); waits until each pose settled. Returns an\n"
          "ApproachedMove (its .warnings say when a lower limit cut the take-up short).")
      .def("within_limits", [](SerialLinkHolder& h, const PanTiltModel& model) { return device::within_board_limits(model, h.get().limits()); },
           "model"_a, py::call_guard<py::gil_scoped_release>(),
           "The model with its servo limits narrowed to the board's, as pt_aim --device plans within:\n"
           "aim() with it returns out_of_limits for what the board would refuse. DeviceError when they\n"
           "leave no range holding the rest pulse.")
      .def("status", [](SerialLinkHolder& h) { return h.get().status(); }, py::call_guard<py::gil_scoped_release>(),
           "The board's ServoStatus.")
      .def("limits", [](SerialLinkHolder& h) { return h.get().limits(); }, py::call_guard<py::gil_scoped_release>(),
           "The board's ServoLimits.")
      .def("wait_until_settled", [](SerialLinkHolder& h, double timeout_s) { return h.get().wait_until_settled(timeout_s); },
           "timeout_s"_a = 5.0, py::call_guard<py::gil_scoped_release>(),
           "Polls the status until both servos reached their targets; DeviceError after timeout_s.")
      .def_property_readonly("firmware", [](SerialLinkHolder& h) { return h.get().firmware(); }, "The firmware's name and version.")
      .def("now_s", [](SerialLinkHolder& h) { return h.get().now_s(); }, "The board's clock (s): the host's steady clock.")
      .def("wait_s", [](SerialLinkHolder& h, double seconds) { h.get().wait_s(seconds); }, "seconds"_a,
           py::call_guard<py::gil_scoped_release>(), "Waits on the board's clock.")
      .def("close", [](SerialLinkHolder& h) { h.link.reset(); }, py::call_guard<py::gil_scoped_release>(),
           "Releases the port; later calls raise DeviceError.")
      .def("__enter__", [](SerialLinkHolder& h) -> SerialLinkHolder& { return h; }, py::return_value_policy::reference)
      .def("__exit__", [](SerialLinkHolder& h, const py::args&) { h.link.reset(); });

  m.def(
      "open_serial_link",
      [](const std::string& port, double banner_timeout_s, double reply_timeout_s, int attempts) {
        device::SerialOptions options;
        options.banner_timeout_s = banner_timeout_s;
        options.reply_timeout_s = reply_timeout_s;
        options.attempts = attempts;
        return SerialLinkHolder{device::open_serial_link(port, options)};
      },
      "port"_a, "banner_timeout_s"_a = device::SerialOptions{}.banner_timeout_s,
      "reply_timeout_s"_a = device::SerialOptions{}.reply_timeout_s, "attempts"_a = device::SerialOptions{}.attempts,
      py::call_guard<py::gil_scoped_release>(),
      "Opens the board's serial port (115200 baud; pt_fwsim's pty too), waits for its banner (opening\n"
      "resets an Uno) and checks it is the pantilt firmware. Raises DeviceError: no such port,\n"
      "permission denied (with the group to join), not this firmware, no reply.");
}

}  // namespace pantilt::python
