"""Course keeping: the inner loop from desired heading to rudder."""

from mvff.control.course import CourseController, RudderLimits

__all__ = ["CourseController", "RudderLimits"]
