# expect: name
description: a scene without its required name
