"""Controllers: the DOFC of eq. (8), its exact discretisation, python-control interop; the
time-stamped receiver of the random-delay limit; reading either from a file."""
from .controller import ControllerMatrices, DOFController, discretise_zoh
from .files import controller_from_dict, is_receiver, load_controller
from .timestamped import TimeStampedLQG

__all__ = ["ControllerMatrices", "DOFController", "discretise_zoh", "TimeStampedLQG", "load_controller",
           "controller_from_dict", "is_receiver"]
