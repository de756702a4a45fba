"""Library code behind the tools: bisection, reproduction of the study, link clients."""
