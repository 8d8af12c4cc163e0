# The empty overlay: shoal as the scenario files ship it.
description: shoal as shipped
