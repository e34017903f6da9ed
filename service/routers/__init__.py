"""One router per resource: plans (translate, check, execute), the KB, health and problems."""
